"""Transferability weights (§4.2): one GAIL per cluster in the target env (``transfer``), D_k
turned into weights (``transferability``), the compared methods one module each (``methods/``,
their shape ``method``, found by ``registry``; the replay baselines share ``tracking``), and
weighing new demonstrations (``scoring``, ``novelty``, ``adaptation``)."""
