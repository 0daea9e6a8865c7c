#!/usr/bin/env python3
"""Whole-command benchmark of affmetrics against the Python evaluators (issues 7 and 16).

One command, from anywhere (only the standard library is needed to start it):

    python3 scripts/bench/run.py            # default: 2,000 pairs, 5 runs each, ~8-10 min
    python3 scripts/bench/run.py --quick    # 500 pairs, 3 runs, small baseline subsets, ~2 min
    python3 scripts/bench/run.py --skip-baselines   # affmetrics only (rerun after a Rust change)

What it does:
  1. creates (or reuses) the venv scripts/bench/.venv with the pinned
     scripts/bench/requirements.txt (numpy, scipy, Pillow, pysodmetrics, ...);
  2. `cargo build --release` (skip with --no-build, or give --bin);
  3. generates a UMD-like synthetic set with scripts/make_dataset.py into a
     cache dir (default /tmp/affmetrics-bench; reused while the generator and
     its parameters are unchanged) and hard-links the subsets it times;
  4. times whole commands (wall clock of the process, interleaved round-robin
     so that a load spike on this shared machine hits every configuration):
       affmetrics score --metrics all|jaccard|fwb|none|boundary, each --jobs 1 and 2;
       scripts/bench/numpy_eval.py (one process, the paper evaluator's way) on
         a subset, scaled per pair;
       scripts/bench/pysod_eval.py (py_sod_metrics.WeightedFmeasure) on a
         subset, scaled per class-image;
  5. checks that the NumPy evaluator and PySODMetrics give affmetrics' numbers
     on their subsets (confusion counts identical, J/P/R/Dice/F-beta within
     --tolerance, default 1e-9);
  6. measures the peak RSS of `score` (all metrics) for 1,000 vs 4,000 pairs
     with /usr/bin/time -v;
  7. prints a Markdown report (timings, ratios with their targets and PASS/MISS,
     RSS, checks) on stdout, progress on stderr, and writes
     scripts/bench/results/latest.json (every single run, nothing dropped) and
     latest.md (plus timestamped copies).

Exit status: 0 when every command ran and every agreement check held (a
missed performance target is reported, not an error), 1 otherwise.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import hashlib
import json
import os
import platform
import re
import resource
import shutil
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
VENV = os.path.join(HERE, ".venv")
REQUIREMENTS = os.path.join(HERE, "requirements.txt")
RESULTS = os.path.join(HERE, "results")
GENERATOR = os.path.join(ROOT, "scripts", "make_dataset.py")
UPSCALE = os.path.join(HERE, "upscale.py")
NUMPY_EVAL = os.path.join(HERE, "numpy_eval.py")
PYSOD_EVAL = os.path.join(HERE, "pysod_eval.py")

DEFAULTS = dict(pairs=2000, repeat=5, numpy_pairs=200, numpy_repeat=3, pysod_pairs=100,
                pysod_repeat=3, rss_pairs="1000,4000", rss_jobs="1,2")
QUICK = dict(pairs=500, repeat=3, numpy_pairs=50, numpy_repeat=2, pysod_pairs=30,
             pysod_repeat=3, rss_pairs="1000,4000", rss_jobs="2")
MODES = ["all", "jaccard", "fwb", "none", "boundary"]
# Baselines run single-threaded, as the paper's evaluator does.
SINGLE_THREAD_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
                     "OPENCV_FOR_THREADS_NUM": "1"}


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def loadavg() -> list[float]:
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:
        return []


def sha256_file(path: str) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def run_quiet(argv: list[str], **kw) -> subprocess.CompletedProcess:
    return subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kw)


def die(msg: str, output: str = "") -> None:
    if output:
        log(output[-4000:])
    sys.exit(f"run.py: {msg}")


# ------------------------------------------------------------------ setup
def ensure_venv(python: str | None) -> str:
    """The interpreter of the baselines: --python, or scripts/bench/.venv."""
    if python:
        return python
    py = os.path.join(VENV, "bin", "python")
    marker = os.path.join(VENV, ".requirements.sha256")
    want = sha256_file(REQUIREMENTS)
    if os.path.exists(py) and os.path.exists(marker) and open(marker).read().strip() == want:
        return py
    log(f"[venv] creating {VENV} and installing {os.path.relpath(REQUIREMENTS, ROOT)} ...")
    t0 = time.perf_counter()
    r = run_quiet([sys.executable, "-m", "venv", "--clear", VENV])
    if r.returncode:
        die("python -m venv failed", r.stdout)
    r = run_quiet([py, "-m", "pip", "install", "--disable-pip-version-check", "-q", "-r", REQUIREMENTS])
    if r.returncode:
        die("pip install failed", r.stdout)
    with open(marker, "w") as f:
        f.write(want + "\n")
    log(f"[venv] ready in {time.perf_counter() - t0:.0f} s")
    return py


def build(args) -> str:
    if args.bin:
        return os.path.abspath(args.bin)
    binary = os.path.join(ROOT, "target", "release", "affmetrics")
    if not args.no_build:
        log("[build] cargo build --release ...")
        t0 = time.perf_counter()
        r = run_quiet(["cargo", "build", "--release", "--quiet"], cwd=ROOT)
        if r.returncode:
            die("cargo build --release failed (rerun with --no-build to time the existing binary)", r.stdout)
        log(f"[build] done in {time.perf_counter() - t0:.0f} s")
    if not os.path.exists(binary):
        die(f"{binary} not found")
    return binary


def build_floor(cache: str) -> str | None:
    """scripts/bench/decode_floor (png crate only), built into the cache."""
    target = os.path.join(cache, "decode-floor-target")
    log("[build] decode_floor (independent decode-only pass) ...")
    r = run_quiet(["cargo", "build", "--release", "--quiet", "--manifest-path",
                   os.path.join(HERE, "decode_floor", "Cargo.toml"), "--target-dir", target])
    if r.returncode:
        log("[build] decode_floor failed; its rows are left out\n" + r.stdout[-2000:])
        return None
    return os.path.join(target, "release", "decode_floor")


def pin_binary(binary: str, cache: str) -> str:
    """A private copy of the binary, so that a concurrent `cargo build` in the work tree
    cannot swap it in the middle of the runs."""
    sha = sha256_file(binary)
    d = os.path.join(cache, "bin")
    os.makedirs(d, exist_ok=True)
    dst = os.path.join(d, f"affmetrics-{sha[:16]}")
    if not os.path.exists(dst):
        tmp = dst + f".tmp{os.getpid()}"
        shutil.copy2(binary, tmp)
        os.replace(tmp, dst)
    return dst


def git_info() -> dict:
    def git(*a):
        r = subprocess.run(["git", "-C", ROOT, *a], capture_output=True, text=True)
        return r.stdout.strip() if r.returncode == 0 else None
    changed = git("status", "--porcelain", "--", "src", "Cargo.toml", "Cargo.lock", "build.rs")
    return {"commit": git("rev-parse", "HEAD"), "branch": git("rev-parse", "--abbrev-ref", "HEAD"),
            "rust_changes_not_committed": len(changed.splitlines()) if changed else 0}


def machine_info() -> dict:
    cpu = None
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    mem = None
    try:
        with open("/proc/meminfo") as f:
            mem = f.readline().split(":", 1)[1].strip()
    except OSError:
        pass
    rustc = subprocess.run(["rustc", "-V"], capture_output=True, text=True).stdout.strip() or None
    return {"cpus": os.cpu_count(), "cpu_model": cpu, "mem_total": mem, "kernel": platform.release(),
            "python_harness": platform.python_version(), "rustc": rustc}


# ------------------------------------------------------------------ data
def ensure_dataset(args, py: str, need: int) -> str:
    """Generate (or reuse) `need` pairs; returns the base dir with gt/ and pred/."""
    key = f"synth-{args.width}x{args.height}-c{args.classes}-s{args.seed}"
    base = os.path.join(args.cache, key)
    marker_path = os.path.join(base, ".complete.json")
    gen_sha = sha256_file(GENERATOR)
    marker = None
    if os.path.exists(marker_path):
        with open(marker_path) as f:
            marker = json.load(f)
    if marker and marker.get("generator_sha256") == gen_sha and marker.get("count", 0) >= need:
        log(f"[data] reusing {base} ({marker['count']} pairs)")
        return base
    if marker is None or marker.get("generator_sha256") != gen_sha:
        shutil.rmtree(base, ignore_errors=True)
    argv = [py, GENERATOR, "synthetic", "--count", str(need), "--width", str(args.width),
            "--height", str(args.height), "--classes", str(args.classes), "--seed", str(args.seed),
            "--out", base]
    log(f"[data] generating {need} pairs into {base} ...")
    t0 = time.perf_counter()
    r = run_quiet(argv)
    if r.returncode:
        die("dataset generation failed", r.stdout)
    # Pair i depends only on (seed, i), so a larger count keeps the first pairs identical.
    shutil.rmtree(os.path.join(base, "subsets"), ignore_errors=True)
    with open(marker_path, "w") as f:
        json.dump({"count": need, "generator_sha256": gen_sha,
                   "command": " ".join(os.path.relpath(a, ROOT) if a == GENERATOR else a for a in argv[1:])},
                  f, indent=2)
    log(f"[data] {need} pairs in {time.perf_counter() - t0:.0f} s")
    return base


def subset(base: str, n: int) -> str:
    """base/subsets/n{n}/{gt,pred}: hard links to the first n pairs (sorted by name)."""
    d = os.path.join(base, "subsets", f"n{n}")
    done = os.path.join(d, ".complete")
    if os.path.exists(done):
        return d
    shutil.rmtree(d, ignore_errors=True)
    names = sorted(os.listdir(os.path.join(base, "gt")))[:n]
    if len(names) < n:
        die(f"only {len(names)} pairs in {base}, need {n}")
    for side in ("gt", "pred"):
        os.makedirs(os.path.join(d, side))
        for name in names:
            src, dst = os.path.join(base, side, name), os.path.join(d, side, name)
            try:
                os.link(src, dst)
            except OSError:
                shutil.copy2(src, dst)
    open(done, "w").close()
    return d


def upscaled(d: str, factor: int, py: str) -> str:
    """d upscaled `factor`x by nearest neighbour (scripts/bench/upscale.py), cached beside d."""
    if factor <= 1:
        return d
    out = f"{d.rstrip(os.sep)}-x{factor}"
    done = os.path.join(out, ".complete")
    if os.path.exists(done):
        return out
    shutil.rmtree(out, ignore_errors=True)
    log(f"[data] upscaling {d} {factor}x into {out} ...")
    r = run_quiet([py, UPSCALE, d, out, "--factor", str(factor)])
    if r.returncode:
        die("upscaling failed", r.stdout)
    open(done, "w").close()
    return out


# ------------------------------------------------------------------ running
def busy_cpu_s() -> float | None:
    """CPU-seconds the whole machine has been busy (user+nice+system+irq+softirq+steal)."""
    try:
        with open("/proc/stat") as f:
            v = [int(x) for x in f.readline().split()[1:]]
    except (OSError, ValueError):
        return None
    return (v[0] + v[1] + v[2] + v[5] + v[6] + (v[7] if len(v) > 7 else 0)) / os.sysconf("SC_CLK_TCK")


WAIT_IDLE = {"max_s": 0.0, "threshold": 0.25}


def wait_idle() -> float | None:
    """With --wait-idle S: wait (up to S seconds) until the rest of the machine keeps
    fewer than 0.25 cores busy over half a second. Returns the seconds waited."""
    if WAIT_IDLE["max_s"] <= 0:
        return None
    t0 = time.perf_counter()
    while True:
        b0 = busy_cpu_s()
        time.sleep(0.5)
        b1 = busy_cpu_s()
        waited = time.perf_counter() - t0
        if b0 is None or b1 is None or (b1 - b0) / 0.5 < WAIT_IDLE["threshold"] or waited >= WAIT_IDLE["max_s"]:
            return waited


def timed(argv: list[str], env: dict | None = None) -> dict:
    """Run one command: wall clock of the whole process, its CPU time, and how
    many cores everything else on the machine kept busy meanwhile (`others`)."""
    waited = wait_idle()
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    b0 = busy_cpu_s()
    t0 = time.perf_counter()
    p = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    wall = time.perf_counter() - t0
    b1 = busy_cpu_s()
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    others = None if b0 is None or b1 is None else max(0.0, (b1 - b0 - cpu) / wall)
    rec = {"wall_s": wall, "cpu_s": cpu, "others_cores": others, "rc": p.returncode, "load1": loadavg()[:1]}
    if waited is not None:
        rec["waited_idle_s"] = waited
    if p.returncode:
        rec["stderr_tail"] = (p.stderr or "")[-2000:]
        log(f"  FAILED (exit {p.returncode}): {' '.join(argv)}\n{rec['stderr_tail']}")
    return rec


def stats(runs: list[dict], key: str = "wall_s") -> dict:
    ok = [r[key] for r in runs if r["rc"] == 0]
    if not ok:
        return {"runs": len(runs), "ok": 0}
    oth = [r["others_cores"] for r in runs if r["rc"] == 0 and r.get("others_cores") is not None]
    return {"runs": len(runs), "ok": len(ok), "median": statistics.median(ok), "min": min(ok),
            "max": max(ok), "cpu_median": statistics.median(r["cpu_s"] for r in runs if r["rc"] == 0),
            "others_cores_median": statistics.median(oth) if oth else None}


def score_argv(binary: str, d: str, classes: int, metrics: str, jobs: int, extra=()) -> list[str]:
    return [binary, "score", os.path.join(d, "pred"), os.path.join(d, "gt"), "--classes", str(classes),
            "--metrics", metrics, "--jobs", str(jobs), "-q", *extra]


def affmetrics_json(binary: str, d: str, classes: int) -> dict:
    r = subprocess.run(score_argv(binary, d, classes, "all", 2, ["--format", "json"]),
                       capture_output=True, text=True)
    if r.returncode:
        die(f"affmetrics score --format json failed on {d}", r.stderr)
    return json.loads(r.stdout)


def peak_rss(binary: str, d: str, classes: int, jobs: int) -> dict:
    argv = ["/usr/bin/time", "-v", *score_argv(binary, d, classes, "all", jobs)]
    p = subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr)
    w = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (\S+)", p.stderr)
    rec = {"rc": p.returncode, "max_rss_kb": int(m.group(1)) if m else None,
           "elapsed": w.group(1) if w else None}
    if p.returncode or not m:
        rec["stderr_tail"] = p.stderr[-2000:]
        log(f"  FAILED: {' '.join(argv)}\n{rec['stderr_tail']}")
    return rec


# ------------------------------------------------------------------ checks
def compare(ours: dict, theirs: dict, keys: tuple[str, ...], counts: tuple[str, ...], tol: float) -> dict:
    """Per class, integer counts must be equal, floats within tol (undefined on both sides)."""
    max_diff, n_vals, problems = 0.0, 0, []
    by_id = {c["id"]: c for c in ours["classes"]}
    for tc in theirs["classes"]:
        oc = by_id.get(tc["id"])
        if oc is None:
            problems.append(f"class {tc['id']} missing in affmetrics")
            continue
        for k in counts:
            if oc.get(k) != tc.get(k):
                problems.append(f"class {tc['id']} {k}: affmetrics {oc.get(k)} vs {tc.get(k)}")
        for k in keys:
            a, b = oc.get(k), tc.get(k)
            if a is None or b is None:
                if a is not b:
                    problems.append(f"class {tc['id']} {k}: affmetrics {a} vs {b}")
                continue
            n_vals += 1
            dlt = abs(a - b)
            max_diff = max(max_diff, dlt)
            if not dlt <= tol:
                problems.append(f"class {tc['id']} {k}: affmetrics {a!r} vs {b!r} (|Δ| {dlt:.3g})")
    for k, b in theirs.get("mean", {}).items():
        a = ours["mean"].get(k)
        if a is None or b is None:
            if a is not b:
                problems.append(f"mean {k}: affmetrics {a} vs {b}")
            continue
        n_vals += 1
        max_diff = max(max_diff, abs(a - b))
        if not abs(a - b) <= tol:
            problems.append(f"mean {k}: affmetrics {a!r} vs {b!r}")
    return {"ok": not problems, "max_abs_diff": max_diff, "values_compared": n_vals,
            "counts_compared": list(counts), "tolerance": tol, "problems": problems[:20]}


# ------------------------------------------------------------------ report
def fmt_s(x) -> str:
    return "–" if x is None else (f"{x:.3f}" if x < 10 else f"{x:.2f}" if x < 100 else f"{x:.1f}")


def fmt_x(x) -> str:
    return "–" if x is None else (f"{x:.2f}×" if x < 10 else f"{x:.1f}×" if x < 100 else f"{x:.0f}×")


def div(a, b):
    return None if a is None or b in (None, 0) else a / b


def render(res: dict) -> str:
    L = []
    g, m, ds = res["git"], res["machine"], res["dataset"]
    L.append("## affmetrics whole-command benchmark\n")
    L.append(f"- {res['started']} · commit `{(g['commit'] or '?')[:10]}` ({g['branch']})"
             + (f", **{g['rust_changes_not_committed']} uncommitted Rust change(s)**"
                if g["rust_changes_not_committed"] else "")
             + f" · binary sha256 `{res['binary_sha256'][:12]}`"
             + ("" if res["built_now"] else " (**not rebuilt** by this run: it may predate that commit)")
             + f" · {m['rustc']}")
    oth = [r["others_cores"] for t in res["timings"] for r in t["runs"] if r.get("others_cores") is not None]
    busy = (f"; CPU used by other processes during the timed runs: median {statistics.median(oth):.2f}, "
            f"max {max(oth):.2f} cores" + (" (**noisy: the timings are not of an idle machine**)"
                                           if statistics.median(oth) > 0.2 else "")) if oth else ""
    L.append(f"- machine: {m['cpus']} CPUs ({m['cpu_model']}), {m['mem_total']}; "
             f"load average at start {res['loadavg_start']}, at end {res['loadavg_end']}{busy}")
    L.append(f"- data: `{ds['command']}` → {ds['pairs']} pairs timed ({ds['class_images']} class-images "
             f"with F^w_β), cache `{ds['base']}`")
    a = res["args"]
    base_txt = ("baselines skipped" if a["skip_baselines"] else
                f"NumPy evaluator {a['numpy_repeat']} runs on {a['numpy_pairs']} pairs; PySODMetrics "
                f"{a['pysod_repeat']} runs on {a['pysod_pairs']} pairs")
    L.append(f"- mode: {res['mode']} (affmetrics {a['repeat']} runs each on {a['pairs']} pairs; {base_txt}); "
             "every figure is the wall clock of the whole process, runs interleaved "
             "round-robin; ratios use medians (in brackets: the same ratio from the minima)\n")

    L.append("### Timings\n")
    L.append("| command | pairs | runs ok | median s | min s | max s | ms per pair | ms per class-image "
             "| CPU s (median) | other load (cores) |")
    L.append("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    ci_main = res["dataset"]["class_images"]
    for t in res["timings"]:
        s = t["stats"]
        ok = f"{s['ok']}/{s['runs']}"
        if s["ok"] == 0:
            L.append(f"| {t['label']} | {t['pairs']} | {ok} | – | – | – | – | – | – | – |")
            continue
        ci = t.get("class_images") or (ci_main if t.get("metrics") in ("fwb", "all") else None)
        pci = f"{1e3 * s['median'] / ci:.3f}" if ci else ""
        L.append(f"| {t['label']} | {t['pairs']} | {ok} | {fmt_s(s['median'])} | {fmt_s(s['min'])} | "
                 f"{fmt_s(s['max'])} | {1e3 * s['median'] / t['pairs']:.3f} | {pci} | {fmt_s(s['cpu_median'])} | "
                 f"{'–' if s.get('others_cores_median') is None else format(s['others_cores_median'], '.2f')} |")
        lp = t.get("loop")
        if lp:
            pci = f"{1e3 * lp['median'] / ci:.3f}" if ci else ""
            L.append(f"| ↳ its evaluation loop only (used in the ratios) | {t['pairs']} | {ok} | "
                     f"{fmt_s(lp['median'])} | {fmt_s(lp['min'])} | {fmt_s(lp['max'])} | "
                     f"{1e3 * lp['median'] / t['pairs']:.3f} | {pci} | | |")
    L.append("\n_other load_: median over the runs of the CPU time the rest of the machine used meanwhile "
             "(from /proc/stat, minus the command's own), in cores; on this 2-core machine anything "
             "well above 0 means the command did not have the cores to itself (`--jobs 2` most of all).")
    for note in res["timing_notes"]:
        L.append(f"\n{note}")
    L.append("")

    for group in ("issue 7", "issue 16"):
        rows = [r for r in res["ratios"] if r.get("group", "issue 7") == group]
        if not rows:
            continue
        L.append(f"### Ratios against the targets of {group}\n")
        L.append("| ratio | measured (from minima) | by CPU time | target | |")
        L.append("|---|---:|---:|---|---|")
        for r in rows:
            meas = "not run" if r["value"] is None else (
                fmt_x(r["value"]) + (f" ({fmt_x(r['from_min'])})" if r.get("from_min") is not None else ""))
            verdict = "" if r["pass"] is None else ("PASS" if r["pass"] else "**MISS**")
            cpu = fmt_x(r["by_cpu"]) if r.get("by_cpu") is not None else ""
            L.append(f"| {r['name']} | {meas} | {cpu} | {r['target']} | {verdict} |")
        L.append("")
    L.append("\nPASS/MISS judges the wall-clock ratio of the medians. _By CPU time_: the same ratio of the "
             "median CPU times of the whole processes (user + system; baselines including their start-up): "
             "less sensitive to other load for single-threaded runs, and for `--jobs 2` a measure of work, "
             "not of elapsed time.\n")

    if res["rss"]:
        L.append("### Peak RSS (`/usr/bin/time -v`, `score --metrics all`)\n")
        L.append("| pairs | jobs | max RSS MB | elapsed |")
        L.append("|---:|---:|---:|---|")
        for r in res["rss"]:
            kb = r["max_rss_kb"]
            L.append(f"| {r['pairs']} | {r['jobs']} | {'FAILED' if kb is None else f'{kb * 1024 / 1e6:.1f}'} "
                     f"| {r['elapsed'] or '–'} |")
        L.append("")

    if res["checks"]:
        L.append("### Agreement with affmetrics (`score --format json`)\n")
        for c in res["checks"]:
            v = "PASS" if c["ok"] else "**FAIL**"
            L.append(f"- {c['name']} on the first {c['pairs']} pairs: {v} — {', '.join(c['counts_compared']) or 'no counts'}"
                     f"{' identical' if c['counts_compared'] else ''}, {c['values_compared']} values, "
                     f"max |Δ| = {c['max_abs_diff']:.2g} (tolerance {c['tolerance']:g})")
            for p in c["problems"]:
                L.append(f"  - {p}")
        L.append("")
    if res["where_time_goes"]:
        L.append("### Where the time goes\n")
        for w in res["where_time_goes"]:
            L.append(f"- {w}")
        L.append("")
    if res["failures"]:
        L.append(f"**{res['failures']} command(s) failed** — the runs with `rc` ≠ 0 in the JSON hold "
                 "their stderr.\n")
    return "\n".join(L)


def issue16_ratios(args, R: list, med, cpu_of, np_stats, j1, j2) -> None:
    """The targets of issue 16: against the independent decode floor, the paper's
    evaluator (per image), an earlier build (--baseline-bin) and the thread scaling."""
    def add(name, num, den, target, ok, num_min=None, den_min=None, cpu=None):
        v = div(num, den)
        R.append({"group": "issue 16", "name": name, "value": v, "from_min": div(num_min, den_min),
                  "by_cpu": cpu, "target": target, "pass": None if (v is None or ok is None) else bool(ok(v))})

    for j in args.jobs:
        if not med("floor", j):
            continue
        for mode, what, tgt, limit in (("none", "decode + validate (`--metrics none`)", "≤ 1.3×", 1.3),
                                       ("jaccard", "J only", "≤ 1.5×", 1.5),
                                       ("all", "all metrics", "≤ 3.5×", 3.5)):
            add(f"{what} vs the independent decode floor, `--jobs {j}`", med(mode, j), med("floor", j), tgt,
                lambda v, lim=limit: v <= lim, med(mode, j, "min"), med("floor", j, "min"),
                div(cpu_of(mode, j), cpu_of("floor", j)))
    if j2 and med("all", j2):
        if np_stats and np_stats["loop"]:
            paper = np_stats["loop"]["median"] / np_stats["pairs"]
            src = "the NumPy/SciPy evaluator run here"
        else:
            paper = args.paper_ms / 1e3
            src = f"the paper's evaluator, {args.paper_ms:g} ms per image (`--paper-ms`)"
        add(f"all metrics `--jobs 2` vs {src}, per image", paper, med("all", j2) / args.pairs, "≥ 400×",
            lambda v: v >= 400)
    if j1 and j2 and med("all", j1) and med("all", j2):
        add("`--jobs 2` vs `--jobs 1`, all metrics", med("all", j1), med("all", j2), "≥ 1.85×",
            lambda v: v >= 1.85, med("all", j1, "min"), med("all", j2, "min"))
    for j in args.jobs:
        if med("baseline", j) and med("all", j):
            add(f"all metrics `--jobs {j}`: baseline build vs this one (speed-up)", med("baseline", j),
                med("all", j), "≥ 2×" if j == 1 else "–", (lambda v: v >= 2) if j == 1 else None,
                med("baseline", j, "min"), med("all", j, "min"), div(cpu_of("baseline", j), cpu_of("all", j)))


# ------------------------------------------------------------------ main
def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help=f"smaller run (~2 min): {QUICK}")
    ap.add_argument("--pairs", type=int, help=f"pairs timed with affmetrics (default {DEFAULTS['pairs']})")
    ap.add_argument("--repeat", type=int, help=f"runs of each affmetrics command (default {DEFAULTS['repeat']})")
    ap.add_argument("--numpy-pairs", type=int, help=f"subset for the NumPy evaluator (default {DEFAULTS['numpy_pairs']})")
    ap.add_argument("--numpy-repeat", type=int, help=f"runs of the NumPy evaluator (default {DEFAULTS['numpy_repeat']})")
    ap.add_argument("--pysod-pairs", type=int, help=f"subset for PySODMetrics (default {DEFAULTS['pysod_pairs']})")
    ap.add_argument("--pysod-repeat", type=int, help=f"runs of PySODMetrics (default {DEFAULTS['pysod_repeat']})")
    ap.add_argument("--rss-pairs", help=f"comma-separated sizes for peak RSS (default {DEFAULTS['rss_pairs']})")
    ap.add_argument("--rss-jobs", help=f"--jobs values for the RSS runs (default {DEFAULTS['rss_jobs']}; quick: {QUICK['rss_jobs']})")
    ap.add_argument("--jobs", default="1,2", help="--jobs values timed (default 1,2)")
    ap.add_argument("--skip-baselines", action="store_true", help="time affmetrics only (no venv, no Python baselines)")
    ap.add_argument("--skip-rss", action="store_true")
    ap.add_argument("--skip-floor", action="store_true", help="do not build/time scripts/bench/decode_floor")
    ap.add_argument("--baseline-bin", help="an earlier affmetrics build (e.g. of main before a change), timed "
                                           "round-robin with the others (all metrics, each --jobs) for the "
                                           "speed-up target of issue 16")
    ap.add_argument("--paper-ms", type=float, default=258.0,
                    help="the paper's evaluator, ms per image on this machine (default 258, measured for "
                         "issue 16; the NumPy evaluator's own figure is used instead when it runs)")
    ap.add_argument("--width", type=int, default=640)
    ap.add_argument("--upscale", type=int, default=1, metavar="N",
                    help="time every set upscaled N x by nearest neighbour (3: 1920x1440, 6: 3840x2880), "
                         "made once by scripts/bench/upscale.py and cached beside the set")
    ap.add_argument("--height", type=int, default=480)
    ap.add_argument("--classes", type=int, default=8)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--cache", default=os.environ.get("AFFMETRICS_BENCH_CACHE", "/tmp/affmetrics-bench"),
                    help="dataset cache dir (default /tmp/affmetrics-bench or $AFFMETRICS_BENCH_CACHE)")
    ap.add_argument("--no-build", action="store_true", help="time target/release/affmetrics as it is")
    ap.add_argument("--bin", help="time this affmetrics binary (implies --no-build)")
    ap.add_argument("--python", help="interpreter with the baselines' packages (instead of scripts/bench/.venv)")
    ap.add_argument("--wait-idle", type=float, default=0.0, metavar="S",
                    help="before each timed run, wait up to S seconds for the rest of the machine to use "
                         "< 0.25 cores (default 0: off); steadier figures on a shared machine, longer run")
    ap.add_argument("--tolerance", type=float, default=1e-9)
    ap.add_argument("--out", default=os.path.join(RESULTS, "latest.json"))
    args = ap.parse_args(argv)
    preset = QUICK if args.quick else DEFAULTS
    for k, v in preset.items():
        if getattr(args, k) is None:
            setattr(args, k, v)
    args.rss_pairs = [int(x) for x in str(args.rss_pairs).split(",") if x]
    args.rss_jobs = [int(x) for x in str(args.rss_jobs).split(",") if x]
    args.jobs = [int(x) for x in str(args.jobs).split(",") if x]
    return args


def main(argv=None) -> int:
    args = parse_args(argv)
    WAIT_IDLE["max_s"] = args.wait_idle
    t_start = time.perf_counter()
    la0 = loadavg()
    started = _dt.datetime.now().astimezone().isoformat(timespec="seconds")
    log(f"[bench] {started}; load average {la0} on {os.cpu_count()} CPUs")
    failures: list[dict] = []

    py = None if args.skip_baselines else ensure_venv(args.python)
    built = build(args)
    binary = pin_binary(built, args.cache)
    baseline = pin_binary(os.path.abspath(args.baseline_bin), args.cache) if args.baseline_bin else None
    floor = None if args.skip_floor else build_floor(args.cache)
    # The generator needs numpy, scipy, Pillow: the venv's if there is one.
    venv_py = os.path.join(VENV, "bin", "python")
    gen_py = py or (venv_py if os.path.exists(venv_py) else sys.executable)
    sizes = [args.pairs] + ([] if args.skip_rss else args.rss_pairs)
    if not args.skip_baselines:
        sizes += [args.numpy_pairs, args.pysod_pairs]
    base = ensure_dataset(args, gen_py, max(sizes))
    main_dir = upscaled(subset(base, args.pairs), args.upscale, gen_py)
    with open(os.path.join(base, ".complete.json")) as f:
        gen_cmd = "python3 " + json.load(f)["command"]
    if args.upscale > 1:
        gen_cmd += f", then python3 scripts/bench/upscale.py SET SET-x{args.upscale} --factor {args.upscale}"

    # Untimed: the reference JSON (class-image count), which also warms the page cache.
    ref = affmetrics_json(binary, main_dir, args.classes)
    class_images = sum(c.get("fwb_images") or 0 for c in ref["classes"])
    if ref["images"] != args.pairs:
        die(f"affmetrics saw {ref['images']} images, expected {args.pairs}")

    overridden = [k for k in DEFAULTS if k not in ("rss_pairs", "rss_jobs")
                  and getattr(args, k) != (QUICK if args.quick else DEFAULTS)[k]]
    mode = ("quick" if args.quick else "default") + (" with overrides" if overridden else "")
    res: dict = {
        "schema": 1, "started": started, "mode": mode, "args": {k: v for k, v in vars(args).items()},
        "git": git_info(), "machine": machine_info(), "binary": built, "binary_timed": binary,
        "built_now": not (args.no_build or args.bin),
        "binary_sha256": sha256_file(binary), "loadavg_start": la0,
        "dataset": {"command": gen_cmd, "base": base, "pairs": args.pairs, "class_images": class_images},
        "timings": [], "timing_notes": [], "ratios": [], "rss": [], "checks": [],
        "where_time_goes": [], "failures": 0,
    }

    # ---- affmetrics, round-robin
    configs = [(mode, j) for mode in MODES + (["floor"] if floor else []) + (["baseline"] if baseline else [])
               for j in args.jobs]
    runs: dict[tuple, list] = {c: [] for c in configs}

    def argv_of(mode, j):
        if mode == "floor":
            return [floor, os.path.join(main_dir, "pred"), os.path.join(main_dir, "gt"), str(args.classes), str(j)]
        if mode == "baseline":
            return score_argv(baseline, main_dir, args.classes, "all", j)
        return score_argv(binary, main_dir, args.classes, mode, j)

    log(f"[affmetrics] {len(configs)} configurations x {args.repeat} runs on {args.pairs} pairs ...")
    timed(score_argv(binary, main_dir, args.classes, "none", max(args.jobs)))  # warm-up
    for r in range(args.repeat):
        for mode, j in configs:
            rec = timed(argv_of(mode, j))
            runs[(mode, j)].append(rec)
        line = ", ".join(f"{m}/j{j} {runs[(m, j)][-1]['wall_s']:.2f}" for m, j in configs)
        oth = [runs[c][-1]["others_cores"] for c in configs if runs[c][-1]["others_cores"] is not None]
        log(f"  round {r + 1}/{args.repeat} (load {loadavg()[:1]}, other load "
            f"{statistics.median(oth) if oth else float('nan'):.2f} cores): {line}")
    aff = {}
    for mode, j in configs:
        s = stats(runs[(mode, j)])
        aff[(mode, j)] = s
        label = (f"independent decode floor (`decode_floor … {j}`: png crate + id check)" if mode == "floor"
                 else f"baseline build (`--baseline-bin`) `score --metrics all --jobs {j}`" if mode == "baseline"
                 else f"`affmetrics score --metrics {mode} --jobs {j}`")
        tool = {"floor": "decode_floor", "baseline": "baseline"}.get(mode, "affmetrics")
        res["timings"].append({"label": label, "tool": tool,
                               "metrics": mode, "jobs": j, "pairs": args.pairs, "stats": s,
                               "runs": runs[(mode, j)]})

    def med(mode, j, key="median"):
        return aff.get((mode, j), {}).get(key)

    # ---- baselines
    np_stats = py_stats = None
    np_detail = py_detail = None
    if not args.skip_baselines:
        benv = dict(os.environ, **SINGLE_THREAD_ENV)
        tmpd = os.path.join(RESULTS, "tmp")
        os.makedirs(tmpd, exist_ok=True)
        # Start-up cost of the interpreter with its imports (not part of the per-pair figures).
        imp = [timed([py, "-c", "import numpy, scipy.ndimage, scipy.signal, PIL.Image"], benv) for _ in range(3)]
        imp_py = [timed([py, "-c", "import numpy, PIL.Image, py_sod_metrics"], benv) for _ in range(3)]

        for name, script, n, rep, extra in (("numpy", NUMPY_EVAL, args.numpy_pairs, args.numpy_repeat, []),
                                            ("pysod", PYSOD_EVAL, args.pysod_pairs, args.pysod_repeat, [])):
            d = upscaled(subset(base, n), args.upscale, gen_py)
            ref_sub = affmetrics_json(binary, d, args.classes)
            label = "NumPy/SciPy evaluator" if name == "numpy" else "PySODMetrics WeightedFmeasure"
            log(f"[{name}] {rep} runs on {n} pairs ...")
            recs, docs = [], []
            for i in range(rep):
                out = os.path.join(tmpd, f"{name}-{i}.json")
                rec = timed([py, script, os.path.join(d, "pred"), os.path.join(d, "gt"),
                             "--classes", str(args.classes), "--json", out, *extra], benv)
                if rec["rc"] == 0:
                    with open(out) as f:
                        doc = json.load(f)
                    docs.append(doc)
                    rec["internal_s"] = doc["timing_s"]
                    rec["loop_s"] = doc["timing_s"]["wall" if name == "numpy" else "loop"]
                else:
                    rec["loop_s"] = None
                recs.append(rec)
                log(f"  run {i + 1}/{rep}: {rec['wall_s']:.1f} s (load {loadavg()[:1]})")
            s = stats(recs)
            loops = [r["loop_s"] for r in recs if r["rc"] == 0]
            s_loop = ({"median": statistics.median(loops), "min": min(loops), "max": max(loops)} if loops else {})
            entry = {"label": f"{label} (`{os.path.relpath(script, ROOT)}`), whole process", "tool": name,
                     "pairs": n, "stats": s, "loop": s_loop, "runs": recs,
                     "class_images": docs[0]["class_images"] if docs else None,
                     "startup_s": statistics.median(r["wall_s"] for r in (imp if name == "numpy" else imp_py))}
            res["timings"].append(entry)
            if docs:
                if name == "numpy":
                    chk = compare(ref_sub, docs[0], ("jaccard", "precision", "recall", "dice", "fwb"),
                                  ("tp", "fp", "fn", "tn", "fwb_images"), args.tolerance)
                    chk["name"] = "NumPy/SciPy evaluator: J, P, R, Dice, F^w_β per class and their means"
                    np_stats, np_detail = entry, docs
                else:
                    chk = compare(ref_sub, docs[0], ("fwb",), ("fwb_images",), args.tolerance)
                    chk["name"] = "PySODMetrics: F^w_β per class"
                    py_stats, py_detail = entry, docs
                chk["pairs"] = n
                res["checks"].append(chk)
                log(f"  check: {'PASS' if chk['ok'] else 'FAIL'}, max |Δ| {chk['max_abs_diff']:.2g}")
        shutil.rmtree(tmpd, ignore_errors=True)
        res["timing_notes"].append(
            f"The Python baselines run on the first {args.numpy_pairs} (NumPy) and {args.pysod_pairs} "
            "(PySODMetrics) pairs of the same set, single-threaded; the table shows their whole-process "
            "times, the ratios scale them per pair / per class-image using the time of their evaluation "
            "loop only (decode + metrics, without the interpreter start-up and imports of "
            + (f"{np_stats['startup_s']:.2f} s" if np_stats else "?") + " / "
            + (f"{py_stats['startup_s']:.2f} s" if py_stats else "?")
            + "), which makes the baselines look slightly faster, not slower.")

    # ---- RSS
    if not args.skip_rss:
        for n in args.rss_pairs:
            d = upscaled(subset(base, n), args.upscale, gen_py)
            for j in args.rss_jobs:
                log(f"[rss] {n} pairs, --jobs {j} ...")
                rec = peak_rss(binary, d, args.classes, j)
                rec.update(pairs=n, jobs=j)
                res["rss"].append(rec)

    # ---- ratios
    R = res["ratios"]

    def ratio(name, num, den, target, ok, num_min=None, den_min=None, cpu=None):
        v = div(num, den)
        fm = div(num_min, den_min)
        R.append({"name": name, "value": v, "from_min": fm, "by_cpu": cpu, "target": target,
                  "pass": None if (v is None or ok is None) else bool(ok(v))})

    def cpu_of(mode, j):
        return aff.get((mode, j), {}).get("cpu_median")

    j1, j2 = (1 if 1 in args.jobs else None), (2 if 2 in args.jobs else None)
    if np_stats and np_stats["loop"]:
        np_pp = np_stats["loop"]["median"] / np_stats["pairs"]
        np_pp_min = np_stats["loop"]["min"] / np_stats["pairs"]
        for j in (j1, j2):
            if j and med("all", j):
                ratio(f"all metrics `--jobs {j}` vs NumPy/SciPy evaluator, per pair", np_pp,
                      med("all", j) / args.pairs, "≥ 100×", lambda v: v >= 100,
                      np_pp_min, med("all", j, "min") / args.pairs,
                      div(np_stats["stats"]["cpu_median"] / np_stats["pairs"], cpu_of("all", j) / args.pairs))
        if j1 and med("jaccard", j1):
            np_conf = statistics.median(d["timing_s"]["decode"] + d["timing_s"]["confusion"] for d in np_detail)
            ratio("J only `--jobs 1` vs NumPy evaluator's decode + counting, per pair (info)",
                  np_conf / np_stats["pairs"], med("jaccard", j1) / args.pairs, "–", None)
    if py_stats and py_stats["loop"] and j1 and med("fwb", j1):
        ci_py = py_stats["class_images"]
        ratio("F^w_β only `--jobs 1` vs PySODMetrics, per class-image (whole evaluation: decode + F^w_β)",
              py_stats["loop"]["median"] / ci_py, med("fwb", j1) / class_images, "≥ 15×", lambda v: v >= 15,
              py_stats["loop"]["min"] / ci_py, med("fwb", j1, "min") / class_images,
              div(py_stats["stats"]["cpu_median"] / ci_py, cpu_of("fwb", j1) / class_images))
        steps = [d["timing_s"]["step"] for d in py_detail]
        kern = div(None if med("none", j1) is None else med("fwb", j1) - med("none", j1), class_images)
        ratio("F^w_β kernels only (affmetrics fwb − none, PySODMetrics `step` calls), per class-image (info)",
              statistics.median(steps) / ci_py, kern, "–", None)
    for j in args.jobs:
        if med("none", j):
            ratio(f"J only vs decode only, `--jobs {j}` (lower is better)", med("jaccard", j), med("none", j),
                  "≤ 1.5×", lambda v: v <= 1.5, med("jaccard", j, "min"), med("none", j, "min"),
                  div(cpu_of("jaccard", j), cpu_of("none", j)))
        if med("boundary", j) and med("fwb", j):
            ratio(f"boundary family (`--metrics boundary`) vs F-beta only, `--jobs {j}`", med("boundary", j),
                  med("fwb", j), "≤ 1×", lambda v: v <= 1, med("boundary", j, "min"), med("fwb", j, "min"),
                  div(cpu_of("boundary", j), cpu_of("fwb", j)))
    for j in args.jobs:
        if med("none", j):
            ratio(f"all metrics vs decode only, `--jobs {j}` (lower is better)", med("all", j), med("none", j),
                  "≤ 3×", lambda v: v <= 3, med("all", j, "min"), med("none", j, "min"),
                  div(cpu_of("all", j), cpu_of("none", j)))
    for j in args.jobs:
        if med("floor", j):
            for mode, tgt, okf in (("none", "–", None), ("jaccard", "≤ 1.5×", lambda v: v <= 1.5),
                                   ("all", "≤ 3×", lambda v: v <= 3)):
                ratio(f"{'decode only' if mode == 'none' else 'J only' if mode == 'jaccard' else 'all metrics'} "
                      f"vs the independent decode floor, `--jobs {j}`" + (" (info)" if okf is None else ""),
                      med(mode, j), med("floor", j), tgt, okf, med(mode, j, "min"), med("floor", j, "min"),
                      div(cpu_of(mode, j), cpu_of("floor", j)))
    if j1 and j2:
        for mode in MODES + (["floor"] if floor else []):
            if med(mode, j1) and med(mode, j2):
                ratio(f"`--jobs 2` vs `--jobs 1`, {mode}" + ("" if mode == "all" else " (info)"),
                      med(mode, j1), med(mode, j2), "≥ 1.8×" if mode == "all" else "–",
                      (lambda v: v >= 1.8) if mode == "all" else None, med(mode, j1, "min"), med(mode, j2, "min"))
    issue16_ratios(args, R, med, cpu_of, np_stats, j1, j2)
    ok_rss = [r for r in res["rss"] if r["max_rss_kb"]]
    if len(args.rss_pairs) >= 2:
        lo, hi = min(args.rss_pairs), max(args.rss_pairs)
        for j in args.rss_jobs:
            a = next((r["max_rss_kb"] for r in ok_rss if r["pairs"] == lo and r["jobs"] == j), None)
            b = next((r["max_rss_kb"] for r in ok_rss if r["pairs"] == hi and r["jobs"] == j), None)
            if a and b:
                v = b / a
                mb = max(a, b) * 1024 / 1e6
                R.append({"name": f"peak RSS {hi} vs {lo} pairs, `--jobs {j}` (max {mb:.1f} MB)", "value": v,
                          "from_min": None, "target": "within ±10 % and < 100 MB",
                          "pass": abs(v - 1) <= 0.10 and mb < 100})

    # ---- where the time goes
    W = res["where_time_goes"]
    for j in args.jobs:
        if med("none", j) and med("all", j):
            dec, jac, fwb, al = med("none", j), med("jaccard", j), med("fwb", j), med("all", j)
            W.append(f"affmetrics `--jobs {j}`, per pair: `--metrics none` {1e3 * dec / args.pairs:.2f} ms, "
                     f"+ confusion counts {1e3 * (jac - dec) / args.pairs:+.2f} ms, "
                     f"+ F^w_β {1e3 * (fwb - dec) / args.pairs:+.2f} ms "
                     f"({1e3 * (fwb - dec) / max(1, class_images):.3f} ms per class-image, "
                     f"{class_images / args.pairs:.2f} class-images per pair), all {1e3 * al / args.pairs:.2f} ms")
    for j in args.jobs:
        if med("floor", j) and med("none", j):
            W.append(f"`--jobs {j}`: the independent decode floor is {1e3 * med('floor', j) / args.pairs:.2f} ms per "
                     f"pair; `--metrics none` takes {1e3 * med('none', j) / args.pairs:.2f} ms, i.e. "
                     f"{1e3 * (med('none', j) - med('floor', j)) / args.pairs:+.2f} ms per pair above it")
    if np_detail:
        t = {k: statistics.median(d["timing_s"][k] for d in np_detail) for k in ("decode", "confusion", "fwb", "wall")}
        n = np_stats["pairs"]
        ci = np_detail[0]["class_images"]
        W.append(f"NumPy evaluator, per pair: PIL decode {1e3 * t['decode'] / n:.2f} ms, one-vs-rest counts "
                 f"{1e3 * t['confusion'] / n:.2f} ms, F^w_β {1e3 * t['fwb'] / n:.1f} ms "
                 f"({1e3 * t['fwb'] / max(1, ci):.1f} ms per class-image: full-image EDT + 49-tap convolve2d); "
                 f"F^w_β is {100 * t['fwb'] / t['wall']:.0f} % of its time")
    if py_detail:
        st = statistics.median(d["timing_s"]["step"] for d in py_detail)
        W.append(f"PySODMetrics: {1e3 * st / py_stats['class_images']:.1f} ms per class-image in `step`")

    res["failures"] = sum(1 for t in res["timings"] for r in t["runs"] if r["rc"]) + \
        sum(1 for r in res["rss"] if r["rc"] or not r["max_rss_kb"])
    res["loadavg_end"] = loadavg()
    res["elapsed_s"] = time.perf_counter() - t_start
    shown = os.path.abspath(args.out)
    if shown.startswith(ROOT + os.sep):
        shown = os.path.relpath(shown, ROOT)
    report = render(res) + f"\n_{res['elapsed_s']:.0f} s in all; every run: `{shown}`._\n"
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    with open(args.out, "w") as f:
        json.dump(res, f, indent=2)
        f.write("\n")
    md = os.path.splitext(args.out)[0] + ".md"
    with open(md, "w") as f:
        f.write(report)
    if os.path.abspath(args.out) == os.path.join(RESULTS, "latest.json"):
        shutil.copyfile(args.out, os.path.join(RESULTS, f"{stamp}.json"))
        shutil.copyfile(md, os.path.join(RESULTS, f"{stamp}.md"))
    log(f"[bench] done in {res['elapsed_s']:.0f} s; load average {res['loadavg_end']}; wrote {args.out} and {md}")
    print(report)
    bad = res["failures"] or not all(c["ok"] for c in res["checks"])
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
