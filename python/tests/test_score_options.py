"""Every option of `affmetrics score` has a Python spelling in score()'s
signature, or a documented exclusion: the options come from the binary's
own `--help`, the spellings and exclusions from the table in docs/python.md
(so the table, the binary and the signature cannot drift apart)."""

from __future__ import annotations

import inspect
import re
import subprocess

import affmetrics
from conftest import REPO

TABLE_HEADER = "| `affmetrics score` option | `score()` keyword | notes |"


def cli_options(cli):
    """The long options `affmetrics score --help` lists, and its positionals."""
    text = subprocess.run([cli, "score", "--help"], check=True, capture_output=True, text=True).stdout
    options = re.findall(r"^\s+(?:-\w, )?(--[a-z][a-z0-9-]*)", text, re.M)
    usage = next(line for line in text.splitlines() if line.startswith("Usage:"))
    positionals = re.findall(r"<([A-Z_]+)>", usage)
    return sorted(set(options)), positionals


def doc_table():
    """{CLI option or positional: (keywords, notes)} from docs/python.md."""
    text = (REPO / "docs" / "python.md").read_text()
    start = text.index(TABLE_HEADER)
    rows = {}
    for line in text[start:].splitlines()[2:]:
        if not line.startswith("|"):
            break
        cells = [c.strip() for c in line.strip("|").split("|")]
        assert len(cells) == 3, line
        options = re.findall(r"`([^`]+)`", cells[0])
        keywords = [k.rstrip("=") for k in re.findall(r"`([a-z_]+)=?`", cells[1])]
        for o in options:
            assert o not in rows, f"{o} has two rows"
            rows[o] = (keywords, cells[2])
    return rows


def test_every_cli_option_has_a_keyword_or_a_documented_exclusion(cli):
    options, positionals = cli_options(cli)
    assert "--shard" in options and "--worst" in options and len(options) > 40  # the parse found them
    assert positionals == ["PRED_DIR", "GT_DIR"]
    rows = doc_table()
    params = set(inspect.signature(affmetrics.score).parameters)
    missing = [o for o in options + positionals if o not in rows]
    assert not missing, f"score options with no row in docs/python.md's table: {missing}"
    for option, (keywords, notes) in rows.items():
        assert option in options or option in positionals, f"{option}: no such `score` option"
        if keywords:
            absent = [k for k in keywords if k not in params]
            assert not absent, f"{option}: score() has no keyword {absent}"
        else:
            # An exclusion says why.
            assert len(notes) > 10, f"{option}: excluded without a reason"


def test_every_keyword_of_score_is_in_the_table():
    rows = doc_table()
    documented = {k for keywords, _ in rows.values() for k in keywords}
    # `level` is the Evaluator's name of `ci`, named in its row's notes.
    documented |= {k for _, notes in rows.values() for k in re.findall(r"`([a-z_]+)=`", notes)}
    params = set(inspect.signature(affmetrics.score).parameters)
    assert params - documented == set()


def test_snake_case_is_the_rule():
    """A keyword is the option's name in snake_case, save `--classes` (the
    Evaluator's `num_classes`)."""
    renamed = {}
    for option, (keywords, _) in doc_table().items():
        if option.startswith("--") and keywords:
            snake = option[2:].replace("-", "_")
            if snake not in keywords:
                renamed[option] = keywords
    assert renamed == {"--classes": ["num_classes"]}
