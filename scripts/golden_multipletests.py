#!/usr/bin/env python3
"""Golden adjusted p-values for `affmetrics::adjust_p_values` (Holm and
Bonferroni), computed by statsmodels' `multipletests` — an implementation
independent of ours.

Run once from the repository root, in a venv with statsmodels:

    python3 -m venv /tmp/sm && /tmp/sm/bin/pip install statsmodels numpy
    /tmp/sm/bin/python scripts/golden_multipletests.py \
        > fixtures/stats/expected/multipletests.json

Each family is a list of p-values; `null` is an undefined p-value, which is
not a test (left out of the family and kept undefined). Every float is
written as Python's shortest round-trip repr in a string, so the Rust test
parses it exactly.
"""
import json
import sys

import numpy as np
import statsmodels
from statsmodels.stats.multitest import multipletests

rng = np.random.default_rng(20261218)
families = [
    [0.01, 0.04, None, 0.03],
    [0.0, 0.0, 0.5, 1.0],
    [0.05, 0.05, 0.05, 0.05, 0.01],
    [0.2],
    [],
    [None, None],
    [0.001, 0.0004, 0.9, 0.04, 0.012, 0.012, 0.3, 0.0495],
    # 28 tests, as a 7-class x 4-measure significance table has
    [float(x) for x in rng.uniform(0, 0.2, 28)],
    [float(x) for x in rng.beta(0.3, 2.0, 40)],
]

out = {
    "generator": f"statsmodels {statsmodels.__version__} multipletests, numpy {np.__version__}",
    "families": [],
}
for fam in families:
    defined = [p for p in fam if p is not None]
    entry = {"p": [None if p is None else repr(p) for p in fam]}
    for method in ["holm", "bonferroni"]:
        if defined:
            adj = multipletests(np.array(defined), alpha=0.05, method=method)[1]
        else:
            adj = []
        it = iter(adj)
        entry[method] = [None if p is None else repr(float(next(it))) for p in fam]
    out["families"].append(entry)
json.dump(out, sys.stdout, indent=1)
sys.stdout.write("\n")
