"""Writes fixtures/session/: states of the Python ``Evaluator`` (its pickle
bytes) with what the evaluator answered for them, so that the Rust tests
can check that the library's in-memory session reads every state the
Python package wrote before the session existed, writes it back byte for
byte, and answers the same (``compute()``, ``compute(bootstrap=...)``,
``per_image_csv()``).

These are compatibility fixtures, not golden numbers: the numbers are
checked against independent implementations elsewhere (golden_scores.py,
golden_fbeta.py, golden_bootstrap.py). They were written once by the
Python package as it was just before the session came (the parent of the
commit that added this script, whose Evaluator had its own state code):

    git worktree add /tmp/old "$(git log --format=%H --diff-filter=A -1 -- scripts/session_states.py)^"
    python3 -m venv /tmp/old-venv && /tmp/old-venv/bin/pip install /tmp/old/python numpy
    /tmp/old-venv/bin/python scripts/session_states.py fixtures/session

Per case NAME: NAME.state (the bytes), NAME.json (compute()),
NAME.boot.json (compute(bootstrap=200, seed=3, level=0.9)), NAME.csv
(per_image_csv()); fwb.grouped.json is compute(bootstrap=150,
group_by="dir:1") of case fwb. The case without per-image values (nokeep)
has only its state and document.
"""

import json
import os
import pickle
import sys

import numpy as np

import affmetrics

out = sys.argv[1]
os.makedirs(out, exist_ok=True)
rng = np.random.default_rng(7)


def masks(n, h=9, w=11, c=4):
    return [
        (rng.integers(0, c, (h, w)).astype(np.uint16), rng.integers(0, c, (h, w)).astype(np.uint16))
        for _ in range(n)
    ]


def dump(name, ev, keep=True):
    with open(f"{out}/{name}.state", "wb") as f:
        f.write(ev.__getstate__()["state"])
    with open(f"{out}/{name}.json", "w") as f:
        json.dump(ev.compute(), f, sort_keys=True)
    if keep:
        with open(f"{out}/{name}.boot.json", "w") as f:
            json.dump(ev.compute(bootstrap=200, seed=3, level=0.9), f, sort_keys=True)
        with open(f"{out}/{name}.csv", "w") as f:
            f.write(ev.per_image_csv())


# Given and automatic keys, single pairs and batches, an ignore id, a key
# with a quote.
ms = masks(12)
a = affmetrics.Evaluator(num_classes=4, ignore_index=255)
for i, (p, g) in enumerate(ms[:6]):
    a.update(p, g, key=None if i % 3 == 0 else f"k{i}")
a.update(np.stack([p for p, _ in ms[6:9]]), np.stack([g for _, g in ms[6:9]]))
a.update(np.stack([p for p, _ in ms[9:]]), np.stack([g for _, g in ms[9:]]), keys=["x", "000099", "y'z"])
dump("mixed", a)
# A merge: automatic keys numbered again past every given key.
b = affmetrics.Evaluator(num_classes=4, ignore_index=255)
for i, (p, g) in enumerate(masks(5)):
    b.update(p, g, key=None if i % 2 else f"b{i}")
a2 = pickle.loads(pickle.dumps(a))
a2.merge(b)
dump("merged", a2)
# Named classes, no background, Jaccard only, no per-image values.
c = affmetrics.Evaluator(class_names=["bg", "x", "y"], background=None, metrics="jaccard", keep_per_image=False)
for p, g in masks(4, c=3):
    c.update(p, g)
dump("nokeep", c, keep=False)
# The UMD preset, F-beta only, beta 0.5 with the legacy denominator, keys in folders.
d = affmetrics.Evaluator(preset="umd", metrics="fwb", beta=0.5, fwb_legacy_beta=True)
for i, (p, g) in enumerate(masks(6, c=8)):
    d.update(p, g, key=f"seq{i % 2}/{i}")
dump("fwb", d)
with open(f"{out}/fwb.grouped.json", "w") as f:
    json.dump(d.compute(bootstrap=150, group_by="dir:1"), f, sort_keys=True)
