# oodil pipeline parameters. Change them with `dvc exp run -S key=value`; the README's
# parameter reference explains each one. The paper's own settings are noted beside ours.

scenario: driving        # driving (more scenarios arrive with later stages)
seed: 0                  # seeds demonstration generation and every training run

demos:
  path: null             # a Parquet file of your own demonstrations (traj_id, t, obs at least);
                         # null = generate the scenario's rule-based demonstrations
  fraction: 0.04         # share of the paper's demonstration amounts to generate (paper: 1.0)

driving:                 # the paper's Driving setting (§5.2)
  target: {obstacles: [0.4, 0.25], speed: 1.0}
  sources:               # steps = the paper's interaction steps per source (before `fraction`)
    - {obstacles: [0.1, 0.5], speed: 1.0, steps: 500000}
    - {obstacles: [0.5, 0.25], speed: 1.0, steps: 2500000}
    - {obstacles: [0.25, 0.25], speed: 5.0, steps: 2500000}

cluster:
  sub_length: 15         # sub-trajectory length (paper: Driving 15, MuJoCo and Panda 20)
