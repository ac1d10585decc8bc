"""The paper's comparison methods that score feasibility by replaying demonstrations in the
target env from their start states: ID-Random, ID-GAIL and f-MDP (Cao et al. 2021)."""
