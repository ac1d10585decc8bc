# Stages read params.yaml, which Hydra composes from conf/ on `dvc exp run` (see conf/config.yaml);
# `${scenario}` is the active scenario's block and `source_names` its sources. Each stage's code
# deps are its script and the oodil modules it imports, transitively (tests/test_dvc_deps.py).
stages:
  check:
    cmd: python stages/check.py
    deps:
      - stages/check.py
      - oodil/__init__.py
      - oodil/data
      - oodil/envs
      - oodil/experts.py
      - oodil/extras.py
      - oodil/limits.py
      - oodil/methods.py
      - oodil/model_files.py
      - oodil/paths.py
      - oodil/plots.py
      - oodil/progress.py
      - oodil/report.py
      - oodil/scenarios
      - oodil/settings.py
      - oodil/stage.py
      - oodil/statistics.py
      - oodil/text.py
    params:
      - params.yaml:
    outs:
      - data/checked.txt
  experts:
    foreach: ${source_names}
    do:
      cmd: python stages/experts.py ${item}
      deps:
        - stages/experts.py
        - oodil/__init__.py
        - oodil/data
        - oodil/envs
        - oodil/experts.py
        - oodil/extras.py
        - oodil/limits.py
        - oodil/methods.py
        - oodil/model_files.py
        - oodil/paths.py
        - oodil/plots.py
        - oodil/progress.py
        - oodil/report.py
        - oodil/scenarios
        - oodil/settings.py
        - oodil/stage.py
        - oodil/statistics.py
        - oodil/text.py
        - data/checked.txt
      params:
        - scenario
        - seed
        - experts
        - demos.path
        - ${scenario}.sources.${item}
        - ${scenario}.max_episode_steps
      outs:
        - data/models/experts/${item}
  demos:
    cmd: python stages/demos.py
    deps:
      - stages/demos.py
      - oodil/__init__.py
      - oodil/data
      - oodil/envs
      - oodil/experts.py
      - oodil/extras.py
      - oodil/limits.py
      - oodil/methods.py
      - oodil/model_files.py
      - oodil/paths.py
      - oodil/plots.py
      - oodil/progress.py
      - oodil/report.py
      - oodil/scenarios
      - oodil/settings.py
      - oodil/stage.py
      - oodil/statistics.py
      - oodil/text.py
      - data/models/experts
      - data/checked.txt
    params:
      - scenario
      - seed
      - demos
      - ${scenario}
      - cluster.sub_length
    outs:
      - data/demos/demos.parquet
      - data/demos/sources.json
      - data/plots/demos.png:
          cache: false
    metrics:
      - data/metrics/experts.json:
          cache: false
  cluster:
    cmd: python stages/cluster.py
    deps:
      - stages/cluster.py
      - oodil/__init__.py
      - oodil/clustering
      - oodil/data
      - oodil/envs
      - oodil/experts.py
      - oodil/extras.py
      - oodil/limits.py
      - oodil/methods.py
      - oodil/model_files.py
      - oodil/paths.py
      - oodil/plots.py
      - oodil/progress.py
      - oodil/report.py
      - oodil/scenarios
      - oodil/settings.py
      - oodil/stage.py
      - oodil/standardise.py
      - oodil/statistics.py
      - oodil/text.py
      - oodil/threads.py
      - data/demos/demos.parquet
      - data/checked.txt
    params:
      - seed
      - cluster
    outs:
      - data/clusters/assignments.parquet
      - data/models/cluster
    metrics:
      - data/metrics/cluster.json:
          cache: false
      - data/metrics/cluster_timing.json:
          cache: false
    plots:
      - data/plots/clusters.png:
          cache: false
  transfer:
    cmd: python stages/transfer.py
    deps:
      - stages/transfer.py
      - oodil/__init__.py
      - oodil/adversarial
      - oodil/baselines
      - oodil/clustering
      - oodil/data
      - oodil/envs
      - oodil/experts.py
      - oodil/extras.py
      - oodil/job_cache.py
      - oodil/jobs.py
      - oodil/limits.py
      - oodil/methods.py
      - oodil/model_files.py
      - oodil/novelty.py
      - oodil/parallel.py
      - oodil/paths.py
      - oodil/plots.py
      - oodil/progress.py
      - oodil/provenance.py
      - oodil/report.py
      - oodil/scenarios
      - oodil/scoring.py
      - oodil/settings.py
      - oodil/stage.py
      - oodil/standardise.py
      - oodil/statistics.py
      - oodil/text.py
      - oodil/threads.py
      - oodil/transfer.py
      - oodil/transferability.py
      - oodil/weighting.py
      - data/demos/demos.parquet
      - data/clusters/assignments.parquet
      - data/checked.txt
    params:
      - seed
      - scenario
      - methods
      - n_workers
      - ${scenario}
      - gail
      - transfer
      - baselines
      - cluster
    outs:
      - data/weights
      - data/models/transfer
    metrics:
      - data/metrics/transfer_timing.json:
          cache: false
  imitate:
    cmd: python stages/imitate.py
    deps:
      - stages/imitate.py
      - oodil/__init__.py
      - oodil/adversarial
      - oodil/data
      - oodil/envs
      - oodil/evaluation.py
      - oodil/experts.py
      - oodil/extras.py
      - oodil/imitation.py
      - oodil/job_cache.py
      - oodil/jobs.py
      - oodil/limits.py
      - oodil/methods.py
      - oodil/model_files.py
      - oodil/parallel.py
      - oodil/paths.py
      - oodil/plots.py
      - oodil/progress.py
      - oodil/provenance.py
      - oodil/report.py
      - oodil/scenarios
      - oodil/settings.py
      - oodil/stage.py
      - oodil/standardise.py
      - oodil/statistics.py
      - oodil/text.py
      - oodil/threads.py
      - data/demos/demos.parquet
      - data/weights
      - data/checked.txt
    params:
      - scenario
      - methods
      - n_workers
      - ${scenario}
      - gail
      - imitate
    outs:
      - data/models/policy
    metrics:
      - data/metrics/imitate_timing.json:
          cache: false
    plots:
      - data/plots/learning_curves:   # one CSV per method: dvc plots show draws each
          cache: false
          x: step
          y: return_mean
  evaluate:
    cmd: python stages/evaluate.py
    deps:
      - stages/evaluate.py
      - oodil/__init__.py
      - oodil/data
      - oodil/envs
      - oodil/evaluation.py
      - oodil/experts.py
      - oodil/extras.py
      - oodil/limits.py
      - oodil/methods.py
      - oodil/model_files.py
      - oodil/paths.py
      - oodil/plots.py
      - oodil/progress.py
      - oodil/provenance.py
      - oodil/report.py
      - oodil/scenarios
      - oodil/settings.py
      - oodil/stage.py
      - oodil/statistics.py
      - oodil/text.py
      - data/demos/demos.parquet
      - data/weights
      - data/models/policy
      - data/models/transfer/cost.json
      - data/checked.txt
    params:
      - scenario
      - methods
      - ${scenario}
      - imitate.seeds
      - demos.path
      - evaluate
    metrics:
      - data/metrics/evaluate.json:
          cache: false
      - data/metrics/transfer.json:
          cache: false
      - data/metrics/evaluate_timing.json:
          cache: false
    plots:
      - data/plots/learning_curves.png:
          cache: false
      - data/plots/weights.png:
          cache: false
  finetune:
    cmd: python stages/finetune.py
    deps:
      - stages/finetune.py
      - oodil/__init__.py
      - oodil/adaptation.py
      - oodil/adversarial
      - oodil/clustering
      - oodil/data
      - oodil/envs
      - oodil/evaluation.py
      - oodil/experts.py
      - oodil/extras.py
      - oodil/imitation.py
      - oodil/job_cache.py
      - oodil/jobs.py
      - oodil/limits.py
      - oodil/methods.py
      - oodil/model_files.py
      - oodil/novelty.py
      - oodil/parallel.py
      - oodil/paths.py
      - oodil/plots.py
      - oodil/progress.py
      - oodil/provenance.py
      - oodil/report.py
      - oodil/scenarios
      - oodil/scoring.py
      - oodil/settings.py
      - oodil/stage.py
      - oodil/standardise.py
      - oodil/statistics.py
      - oodil/text.py
      - oodil/threads.py
      - oodil/transfer.py
      - oodil/transferability.py
      - data/demos/demos.parquet
      - data/weights
      - data/models/cluster
      - data/models/transfer
      - data/models/policy
      - data/checked.txt
    params:
      - scenario
      - ${scenario}
      - gail
      - n_workers
      - imitate.seeds
      - evaluate
      - finetune
    outs:
      - data/finetune
    metrics:
      - data/metrics/finetune.json:
          cache: false
