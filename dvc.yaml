# Stages read params.yaml, which Hydra composes from conf/ on `dvc exp run` (see conf/config.yaml);
# `${scenario}` is the active scenario's block and `source_names` its sources. Each stage's code
# deps are its script and the oodil modules it imports, transitively (tests/test_dvc_deps.py).
stages:
  check:
    cmd: python stages/check.py
    deps:
      - stages/check.py
      - oodil/__init__.py
      - oodil/adversarial
      - oodil/imitators
      - oodil/clustering/__init__.py
      - oodil/clustering/contrastive.py
      - oodil/clustering/kmeans.py
      - oodil/clustering/model.py
      - oodil/clustering/windows.py
      - oodil/config/__init__.py
      - oodil/config/settings.py
      - oodil/data/__init__.py
      - oodil/data/atomic.py
      - oodil/data/demos.py
      - oodil/data/digest.py
      - oodil/data/extras.py
      - oodil/data/limits.py
      - oodil/data/names.py
      - oodil/data/minari_datasets.py
      - oodil/data/standardise.py
      - oodil/data/weights.py
      - oodil/envs/__init__.py
      - oodil/envs/driving.py
      - oodil/envs/driving_world.py
      - oodil/envs/exact_math.py
      - oodil/envs/gym_state.py
      - oodil/envs/mujoco_dynamics.py
      - oodil/envs/mujoco_vector.py
      - oodil/envs/panda.py
      - oodil/envs/quiet.py
      - oodil/envs/seeding.py
      - oodil/envs/starts.py
      - oodil/envs/target.py
      - oodil/runtime/__init__.py
      - oodil/runtime/job_cache.py
      - oodil/runtime/jobs.py
      - oodil/runtime/machine.py
      - oodil/runtime/model_files.py
      - oodil/runtime/parallel.py
      - oodil/runtime/paths.py
      - oodil/runtime/progress.py
      - oodil/runtime/stage.py
      - oodil/runtime/threads.py
      - oodil/scenarios
      - oodil/weighting/__init__.py
      - oodil/weighting/method.py
      - oodil/weighting/methods
      - oodil/weighting/novelty.py
      - oodil/weighting/registry.py
      - oodil/weighting/scoring.py
      - oodil/weighting/tracking.py
      - oodil/weighting/transfer.py
      - oodil/weighting/transferability.py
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
        - oodil/config/__init__.py
        - oodil/config/settings.py
        - oodil/data/__init__.py
        - oodil/data/atomic.py
        - oodil/data/demos.py
        - oodil/data/digest.py
        - oodil/data/extras.py
        - oodil/data/limits.py
        - oodil/data/names.py
        - oodil/data/minari_datasets.py
        - oodil/data/weights.py
        - oodil/envs/__init__.py
        - oodil/envs/driving.py
        - oodil/envs/driving_world.py
        - oodil/envs/exact_math.py
        - oodil/envs/gym_state.py
        - oodil/envs/mujoco_dynamics.py
        - oodil/envs/mujoco_vector.py
        - oodil/envs/panda.py
        - oodil/envs/quiet.py
        - oodil/envs/seeding.py
        - oodil/envs/target.py
        - oodil/runtime/__init__.py
        - oodil/runtime/machine.py
        - oodil/runtime/model_files.py
        - oodil/runtime/paths.py
        - oodil/runtime/progress.py
        - oodil/runtime/stage.py
        - oodil/runtime/threads.py
        - oodil/scenarios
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
      - oodil/config/__init__.py
      - oodil/config/settings.py
      - oodil/data/__init__.py
      - oodil/data/atomic.py
      - oodil/data/demos.py
      - oodil/data/digest.py
      - oodil/data/extras.py
      - oodil/data/limits.py
      - oodil/data/names.py
      - oodil/data/minari_datasets.py
      - oodil/data/weights.py
      - oodil/envs/__init__.py
      - oodil/envs/driving.py
      - oodil/envs/driving_world.py
      - oodil/envs/exact_math.py
      - oodil/envs/gym_state.py
      - oodil/envs/mujoco_dynamics.py
      - oodil/envs/mujoco_vector.py
      - oodil/envs/panda.py
      - oodil/envs/quiet.py
      - oodil/envs/seeding.py
      - oodil/envs/target.py
      - oodil/runtime/__init__.py
      - oodil/runtime/machine.py
      - oodil/runtime/model_files.py
      - oodil/runtime/paths.py
      - oodil/runtime/progress.py
      - oodil/runtime/stage.py
      - oodil/runtime/threads.py
      - oodil/scenarios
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
      - oodil/config/__init__.py
      - oodil/config/settings.py
      - oodil/data/__init__.py
      - oodil/data/assignments.py
      - oodil/data/atomic.py
      - oodil/data/demos.py
      - oodil/data/limits.py
      - oodil/data/names.py
      - oodil/data/standardise.py
      - oodil/data/weights.py
      - oodil/reporting/__init__.py
      - oodil/reporting/plots.py
      - oodil/reporting/statistics.py
      - oodil/runtime/__init__.py
      - oodil/runtime/machine.py
      - oodil/runtime/model_files.py
      - oodil/runtime/paths.py
      - oodil/runtime/stage.py
      - oodil/runtime/threads.py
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
      - oodil/imitators
      - oodil/clustering/__init__.py
      - oodil/clustering/contrastive.py
      - oodil/clustering/kmeans.py
      - oodil/clustering/model.py
      - oodil/clustering/windows.py
      - oodil/config/__init__.py
      - oodil/config/settings.py
      - oodil/data
      - oodil/envs/__init__.py
      - oodil/envs/driving.py
      - oodil/envs/driving_world.py
      - oodil/envs/exact_math.py
      - oodil/envs/gym_state.py
      - oodil/envs/mujoco_dynamics.py
      - oodil/envs/mujoco_vector.py
      - oodil/envs/panda.py
      - oodil/envs/quiet.py
      - oodil/envs/seeding.py
      - oodil/envs/starts.py
      - oodil/envs/target.py
      - oodil/runtime
      - oodil/scenarios
      - oodil/weighting/__init__.py
      - oodil/weighting/method.py
      - oodil/weighting/methods
      - oodil/weighting/novelty.py
      - oodil/weighting/registry.py
      - oodil/weighting/scoring.py
      - oodil/weighting/tracking.py
      - oodil/weighting/transfer.py
      - oodil/weighting/transferability.py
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
      - dac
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
      - oodil/imitators
      - oodil/config/__init__.py
      - oodil/config/settings.py
      - oodil/data/__init__.py
      - oodil/data/atomic.py
      - oodil/data/demos.py
      - oodil/data/digest.py
      - oodil/data/extras.py
      - oodil/data/limits.py
      - oodil/data/names.py
      - oodil/data/minari_datasets.py
      - oodil/data/standardise.py
      - oodil/data/weights.py
      - oodil/envs/__init__.py
      - oodil/envs/driving.py
      - oodil/envs/driving_world.py
      - oodil/envs/exact_math.py
      - oodil/envs/gym_state.py
      - oodil/envs/mujoco_dynamics.py
      - oodil/envs/mujoco_vector.py
      - oodil/envs/panda.py
      - oodil/envs/quiet.py
      - oodil/envs/seeding.py
      - oodil/envs/target.py
      - oodil/policy
      - oodil/reporting/__init__.py
      - oodil/reporting/statistics.py
      - oodil/runtime
      - oodil/scenarios
      - data/demos/demos.parquet
      - data/weights
      - data/checked.txt
    params:
      - scenario
      - methods
      - n_workers
      - ${scenario}
      - gail
      - dac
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
      - oodil/adversarial
      - oodil/imitators
      - oodil/config/__init__.py
      - oodil/config/settings.py
      - oodil/data/__init__.py
      - oodil/data/atomic.py
      - oodil/data/demos.py
      - oodil/data/digest.py
      - oodil/data/extras.py
      - oodil/data/limits.py
      - oodil/data/names.py
      - oodil/data/minari_datasets.py
      - oodil/data/standardise.py
      - oodil/data/weights.py
      - oodil/envs/__init__.py
      - oodil/envs/driving.py
      - oodil/envs/driving_world.py
      - oodil/envs/exact_math.py
      - oodil/envs/gym_state.py
      - oodil/envs/mujoco_dynamics.py
      - oodil/envs/mujoco_vector.py
      - oodil/envs/panda.py
      - oodil/envs/quiet.py
      - oodil/envs/seeding.py
      - oodil/envs/target.py
      - oodil/policy/__init__.py
      - oodil/policy/evaluation.py
      - oodil/reporting/__init__.py
      - oodil/reporting/plots.py
      - oodil/reporting/statistics.py
      - oodil/runtime/__init__.py
      - oodil/runtime/machine.py
      - oodil/runtime/model_files.py
      - oodil/runtime/paths.py
      - oodil/runtime/progress.py
      - oodil/runtime/provenance.py
      - oodil/runtime/stage.py
      - oodil/runtime/threads.py
      - oodil/scenarios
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
      - oodil/adversarial
      - oodil/imitators
      - oodil/clustering/__init__.py
      - oodil/clustering/contrastive.py
      - oodil/clustering/kmeans.py
      - oodil/clustering/model.py
      - oodil/clustering/windows.py
      - oodil/config/__init__.py
      - oodil/config/settings.py
      - oodil/data/__init__.py
      - oodil/data/atomic.py
      - oodil/data/demos.py
      - oodil/data/digest.py
      - oodil/data/extras.py
      - oodil/data/limits.py
      - oodil/data/names.py
      - oodil/data/minari_datasets.py
      - oodil/data/standardise.py
      - oodil/data/weights.py
      - oodil/envs/__init__.py
      - oodil/envs/driving.py
      - oodil/envs/driving_world.py
      - oodil/envs/exact_math.py
      - oodil/envs/gym_state.py
      - oodil/envs/mujoco_dynamics.py
      - oodil/envs/mujoco_vector.py
      - oodil/envs/panda.py
      - oodil/envs/quiet.py
      - oodil/envs/seeding.py
      - oodil/envs/starts.py
      - oodil/envs/target.py
      - oodil/policy
      - oodil/reporting/__init__.py
      - oodil/reporting/statistics.py
      - oodil/runtime
      - oodil/scenarios
      - oodil/weighting/__init__.py
      - oodil/weighting/adaptation.py
      - oodil/weighting/method.py
      - oodil/weighting/novelty.py
      - oodil/weighting/scoring.py
      - oodil/weighting/transfer.py
      - oodil/weighting/transferability.py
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
      - dac
      - n_workers
      - imitate.seeds
      - evaluate
      - finetune
    outs:
      - data/finetune
    metrics:
      - data/metrics/finetune.json:
          cache: false
