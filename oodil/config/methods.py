"""The methods the pipeline compares, and where each one's weights come from."""

from __future__ import annotations

# method -> how its transferability is measured
CLUSTERED_GAIL = {"ours": "the cluster stage's assignments, one GAIL per cluster",
                  "ours_no_cluster": "one GAIL over all demonstrations (K = 1)",
                  "kmeans": "k-means on sub-trajectories (Appendix C.6), one GAIL per cluster"}
UNIFORM = {"naive_gail": "every transition weighted 1"}
FEASIBILITY = {"id_random": "inverse dynamics fitted on random actions, closed-loop replay",
               "id_gail": "inverse dynamics fitted on a GAIL policy's rollouts, closed-loop "
                          "replay",
               "fmdp": "a tracking policy per group of the cluster stage's clusters (f-MDP), "
                       "exp(-distance)",
               "fmdp_oracle": "f-MDP with the true demonstrator groups (`source`): information "
                              "no user has"}
ORACLE = {"oracle": "weight = the `transferable` label: an upper bound no user has"}
METHODS = {**CLUSTERED_GAIL, **UNIFORM, **FEASIBILITY, **ORACLE}


def check_methods(methods: list[str]) -> None:
    unknown = [m for m in methods if m not in METHODS]
    if unknown:
        raise ValueError(f"unknown methods {unknown}; known: {', '.join(METHODS)}")
    if not methods:
        raise ValueError("params 'methods' lists no method")
