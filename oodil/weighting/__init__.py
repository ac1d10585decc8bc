"""Transferability weights (§4.2): one GAIL per cluster in the target env (``transfer``), D_k
turned into weights (``transferability``), the methods and baselines (``registry``,
``baselines/``), and weighing new demonstrations (``scoring``, ``novelty``, ``adaptation``)."""
