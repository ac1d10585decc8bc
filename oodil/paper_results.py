"""The paper's published returns (Appendix C, Tables 2-4), for `oodil report` to print beside
ours. Composition = trajectories from sources (i):(ii):(iii):(iv) in the order of the
scenario's conf file; each cell is (mean, std) of the return on the target."""

from __future__ import annotations

# the paper's f-MDP grouped demonstrations by their demonstrator: our fmdp_oracle
_COLUMNS = ("naive_gail", "fmdp_oracle", "id_random", "id_gail", "ours")


def _table(rows: dict[str, tuple[tuple[float, float], ...]]) -> dict[str, dict]:
    return {comp: dict(zip(_COLUMNS, cells, strict=True)) for comp, cells in rows.items()}


PAPER = {
    "hopper": _table({  # Table 2
        "1:1:1:1": ((2926, 468), (2947, 412), (1547, 362), (2287, 315), (3259, 198)),
        "1:1:2:2": ((2845, 360), (2662, 699), (1335, 787), (2022, 253), (3261, 206)),
        "1:1:5:5": ((2761, 358), (2361, 537), (1176, 154), (1042, 730), (3104, 340)),
        "1:1:10:10": ((2137, 685), (2791, 468), (836, 218), (1314, 412), (3049, 331)),
        "1:1:25:25": ((1083, 244), (1040, 760), (908, 191), (714, 82), (3113, 413)),
        "1:1:50:50": ((739, 184), (1276, 458), (764, 260), (671, 126), (2890, 556)),
    }),
    "walker2d": _table({  # Table 3
        "1:2:2:2": ((318, 290), (283, 190), (1688, 218), (1703, 175), (2077, 216)),
        "1:2:5:5": ((288, 72), (249, 37), (345, 92), (328, 39), (1731, 73)),
        "1:2:10:10": ((327, 65), (213, 48), (311, 29), (349, 30), (1664, 166)),
        "1:2:20:20": ((287, 74), (339, 131), (345, 73), (320, 64), (1629, 87)),
    }),
    "halfcheetah": _table({  # Table 4
        "2:2:1:1": ((2389, 897), (404, 246), (2031, 312), (2210, 86), (3008, 117)),
        "2:2:2:2": ((2882, 84), (247, 308), (2126, 110), (2067, 86), (2997, 209)),
        "2:2:5:5": ((2201, 502), (1613, 409), (-327, 119), (1273, 546), (3246, 134)),
        "2:2:10:10": ((2367, 897), (389, 232), (1808, 146), (1315, 414), (2981, 71)),
    }),
}


def paper_cell(scenario: str, composition: str, method: str) -> tuple[float, float] | None:
    return PAPER.get(scenario, {}).get(composition, {}).get(method)
