"""Cross-check ``oodil.reporting.statistics`` against rliable itself, in a separate environment.

rliable 1.2.0 cannot be installed beside our pinned pandas 3 (its ``arch < 8`` fails to
import), so this runs in a throw-away venv:

    python3 -m venv /tmp/rlv && /tmp/rlv/bin/pip install rliable==1.2.0 "pandas<3"
    /tmp/rlv/bin/python experiments/rliable_crosscheck.py rliable   # prints rliable's figures
    .venv/bin/python experiments/rliable_crosscheck.py oodil        # prints ours

Same data (10 runs of two methods, one task): the point estimates must be equal and the 95 %
intervals equal up to bootstrap noise.
"""

import sys

import numpy as np

rng = np.random.default_rng(7)
a, b = rng.normal(300, 80, (10, 1)), rng.normal(250, 120, (10, 1))

if sys.argv[1:] == ["rliable"]:
    from rliable import library as rly
    from rliable import metrics

    np.random.seed(0)
    pe, ie = rly.get_interval_estimates(
        {"a": a}, lambda x: np.array([metrics.aggregate_iqm(x)]), reps=50_000)
    print("IQM", pe["a"][0], ie["a"].ravel())
    pe, ie = rly.get_interval_estimates(
        {"ab": [a, b]}, lambda x, y: np.array([metrics.probability_of_improvement(x, y)]),
        reps=20_000)
    print("P(a > b)", pe["ab"][0], ie["ab"].ravel())
else:
    from oodil.reporting.statistics import improvement_with_ci, iqm_with_ci

    print("IQM", iqm_with_ci(a))
    print("P(a > b)", improvement_with_ci(a, b, reps=20_000))
