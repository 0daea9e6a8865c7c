"""Shared fixtures: the repository's bundled datasets and the `affmetrics`
command-line binary the Python results are checked against."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import affmetrics

REPO = Path(__file__).resolve().parents[2]
FIXTURES = REPO / "fixtures"
UMD_MINI = FIXTURES / "umd-mini"


def _find_cli() -> "str | None":
    env = os.environ.get("AFFMETRICS_BIN")
    if env:
        if not Path(env).is_file():
            raise RuntimeError(f"AFFMETRICS_BIN={env} is not a file")
        return env
    for profile in ("debug", "release"):
        p = REPO / "target" / profile / "affmetrics"
        if p.is_file():
            return str(p)
    return shutil.which("affmetrics")


@pytest.fixture(scope="session")
def cli() -> str:
    path = _find_cli()
    if path is None:
        pytest.skip(
            "no affmetrics binary: run `cargo build` at the repository root, "
            "or point AFFMETRICS_BIN at one"
        )
    return path


@pytest.fixture(scope="session")
def run_cli(cli, tmp_path_factory):
    """Runs `affmetrics score` with extra arguments; returns (summary JSON,
    per-image CSV text)."""

    def run(pred_dir, gt_dir, *args: str):
        out = tmp_path_factory.mktemp("cli")
        js, pi = out / "summary.json", out / "per_image.csv"
        cmd = [cli, "score", str(pred_dir), str(gt_dir), "-q", "--json", str(js),
               "--per-image", str(pi), *args]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        return json.loads(js.read_text()), pi.read_text()

    return run


def fixture_pairs(root: Path = UMD_MINI, gt_suffix: str = ""):
    """(key, pred path, gt path) of a fixture set, sorted by key: pairs by
    relative path without extension, as docs say `score` pairs files."""
    gts = {}
    for p in sorted((root / "gt").rglob("*")):
        if p.is_file():
            rel = p.relative_to(root / "gt").with_suffix("")
            key = str(rel)
            if gt_suffix and key.endswith(gt_suffix):
                key = key[: -len(gt_suffix)]
            gts[key] = p
    preds = {}
    for p in sorted((root / "pred").rglob("*")):
        if p.is_file():
            preds[str(p.relative_to(root / "pred").with_suffix(""))] = p
    assert sorted(gts) == sorted(preds)
    return [(k, preds[k], gts[k]) for k in sorted(gts)]


@pytest.fixture(scope="session")
def umd_masks():
    """The 20 umd-mini pairs as arrays: [(key, pred, gt)]."""
    return [(k, affmetrics.read_mask(p), affmetrics.read_mask(g)) for k, p, g in fixture_pairs()]


NUMBERS = ("images", "pixel_accuracy", "metrics", "classes", "mean")


def numbers(doc):
    """The measured part of a summary document (no provenance fields)."""
    return {k: doc[k] for k in NUMBERS}


def rng(seed=0):
    return np.random.default_rng(seed)
