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

cluster:                 # sequence-based contrastive clustering (§4.1, Appendix B)
  method: contrastive    # contrastive (paper) | kmeans (Appendix C.6) | none (w/o Cluster)
  n_clusters: 10         # K at initialisation (paper: Driving 10, MuJoCo 5, Panda 10)
  sub_length: 15         # states per sub-trajectory (paper: Driving 15, MuJoCo and Panda 20)
  stride: 1              # rows between a sub-trajectory's states (1 = contiguous; the authors'
                         # code uses the paper's length as this stride)
  hidden: 128            # LSTM hidden size (paper)
  batch_size: 128        # trajectories per batch, two sub-trajectories each (paper)
  lr: 0.01               # Adam learning rate (paper)
  lam: 0.01              # λ of the joint loss, Eq. 3 (paper)
  temperature: 1.0       # cosine similarities are divided by this (paper: 1, plain cosine)
  pretrain_iters: 200    # contrastive-only iterations before the centres exist (paper)
  joint_iters: 2000      # joint-loss iterations (paper)
  batch_sampling: length # length: trajectories drawn in proportion to their length (every
                         # state counts once); uniform: every trajectory alike (paper)
  centre_init: kmeans++  # kmeans++ on sub-trajectory representations | random (paper)
  init_max_windows: 5000 # sub-trajectories whose representations seed the centres
  kmeans_max_windows: 20000  # sub-trajectories given to k-means (method kmeans)
  far_quantile: 0.99     # a new trajectory farther from its centre than this quantile of the
                         # training distances is flagged "far"
