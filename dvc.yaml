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
