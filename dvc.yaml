stages:
  demos:
    cmd: python stages/demos.py
    deps:
      - stages/demos.py
      - oodil/scenarios
      - oodil/envs
      - oodil/data
    params:
      - scenario
      - seed
      - demos
      - driving
      - cluster.sub_length
    outs:
      - data/demos/demos.parquet
      - data/demos/sources.json
      - data/plots/demos.png:
          cache: false
  cluster:
    cmd: python stages/cluster.py
    deps:
      - stages/cluster.py
      - oodil/clustering
      - data/demos/demos.parquet
    params:
      - seed
      - cluster
    outs:
      - data/clusters/assignments.parquet
      - data/models/cluster
    metrics:
      - data/metrics/cluster.json:
          cache: false
    plots:
      - data/plots/clusters.png:
          cache: false
