#!/usr/bin/env python3
"""Run the paper's evaluator (`aff-seg-eval`, `src/eval_toolkit.py`) on tiny
hand-made cases and print what it does, beside what `affmetrics score` does
on the same files. docs/reproducing.md ("Pitfalls of the paper's evaluator")
shows the output.

Nothing of the evaluator is copied here: the script runs it as a separate
process from a checkout you provide. Get one (a clone of
https://github.com/apicis/aff-seg-eval; the run shown in the docs used its
latest version, last changed on 2024-11-24) and two venvs with the packages
its README names, one with pandas older than 3 and one with pandas 3:

    git clone https://github.com/apicis/aff-seg-eval /tmp/aff-seg-eval
    python3 -m venv /tmp/pd2
    /tmp/pd2/bin/pip install numpy opencv-python-headless scipy scikit-learn \
        tqdm pillow "pandas<3"
    python3 -m venv /tmp/pd3
    /tmp/pd3/bin/pip install numpy opencv-python-headless scipy scikit-learn \
        tqdm pillow "pandas>=3"
    /tmp/pd2/bin/python scripts/paper_evaluator_pitfalls.py /tmp/aff-seg-eval \
        --python /tmp/pd2/bin/python --python /tmp/pd3/bin/python \
        --affmetrics target/debug/affmetrics

Every case runs with the first `--python` (default: this interpreter), which
must have pandas < 3 (under pandas 3 every case stops at the same TypeError);
the pandas case runs with each one given. Without `--affmetrics` only the
evaluator is run. The masks are written with NumPy and Pillow into a
temporary folder, removed at the end unless `--keep DIR` names a folder to
keep them in (it must not exist yet).

The exit status is 0 when every case ran (whatever the evaluator did), 2 when
the checkout or an interpreter is missing.
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image

# Two 4x6 annotations over classes 0..2 and predictions with a few errors.
GT = [
    np.array([[0, 0, 1, 1, 0, 0],
              [0, 1, 1, 1, 2, 0],
              [0, 1, 1, 2, 2, 0],
              [0, 0, 0, 2, 2, 0]]),
    np.array([[0, 0, 0, 0, 0, 0],
              [0, 2, 2, 1, 1, 0],
              [0, 2, 2, 1, 1, 0],
              [0, 0, 0, 0, 0, 0]]),
]
PRED = [
    np.array([[0, 0, 1, 1, 0, 0],
              [0, 1, 1, 1, 2, 2],
              [0, 0, 1, 2, 2, 0],
              [0, 0, 0, 2, 1, 0]]),
    np.array([[0, 0, 0, 0, 0, 0],
              [0, 2, 2, 1, 1, 0],
              [0, 2, 1, 1, 1, 0],
              [0, 0, 0, 0, 2, 0]]),
]
NAMES = ["0001.png", "0002.png"]
# A colour palette of the kind datasets ship (index 0 black, then colours).
PALETTE = [0, 0, 0, 128, 0, 0, 0, 128, 0, 0, 0, 128]


def reference_jaccard(gts, preds, classes):
    """Dataset-level J of classes 1..classes-1 in percent, None when undefined.

    Plain NumPy on the arrays above, as docs/metrics.md section 1.2 defines it:
    counts summed over the images, then divided."""
    out = []
    for c in range(1, classes):
        tp = sum(int(np.sum((g == c) & (p == c))) for g, p in zip(gts, preds))
        union = sum(int(np.sum((g == c) | (p == c))) for g, p in zip(gts, preds))
        out.append(None if union == 0 else round(100 * tp / union, 2))
    return out


def save_gray(path, arr, bits=8):
    path.parent.mkdir(parents=True, exist_ok=True)
    dtype = np.uint8 if bits == 8 else np.uint16
    Image.fromarray(arr.astype(dtype)).save(path)


def save_palette(path, arr):
    path.parent.mkdir(parents=True, exist_ok=True)
    img = Image.frombytes("P", (arr.shape[1], arr.shape[0]), arr.astype(np.uint8).tobytes())
    img.putpalette(PALETTE)
    img.save(path)


def save_rgb(path, arr):
    path.parent.mkdir(parents=True, exist_ok=True)
    colours = np.array(PALETTE, dtype=np.uint8).reshape(-1, 3)
    Image.fromarray(colours[arr]).save(path)


def write_set(root, gt_writer=save_gray, pred_writer=save_gray, gt_names=NAMES,
              pred_names=NAMES, gts=GT):
    """Writes root/pred and root/gt and returns both folders."""
    for name, arr in zip(pred_names, PRED):
        pred_writer(root / "pred" / name, arr)
    for name, arr in zip(gt_names, gts):
        gt_writer(root / "gt" / name, arr)
    return root / "pred", root / "gt"


WARNING = re.compile(r"(\S+\.py):\d+: (\w*Warning): (.*)")


def evaluator_lines(text):
    """The evaluator's result lines, each distinct warning once (with its
    count and the file that raised it, without its folder), and the exception
    that ended a traceback."""
    results, warnings, error = [], {}, None
    for line in text.replace("\r", "\n").splitlines():
        line = line.strip()
        found = WARNING.search(line)
        if line.startswith("Class "):
            results.append(line)
        elif found:
            key = f"{found.group(2)} ({Path(found.group(1)).name}): {found.group(3)}"
            warnings[key] = warnings.get(key, 0) + 1
        elif re.match(r"\w+(Error|Exception): ", line):
            error = line
    shown = [w if n == 1 else f"{w} [x{n}]" for w, n in warnings.items()]
    return results + shown + ([error] if error else [])


def run_evaluator(python, checkout, pred, gt, args, cwd):
    cmd = [python, str(Path(checkout) / "src" / "eval_toolkit.py"),
           "--pred_dir", str(pred), "--ann_dir", str(gt)] + args
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    return proc.returncode, evaluator_lines(proc.stdout + "\n" + proc.stderr)


def cv2_reads(python, path):
    """The ids `cv2.imread(path, cv2.IMREAD_GRAYSCALE)` returns, as the
    evaluator reads every mask, beside the ids written."""
    code = ("import sys, cv2, numpy as np; "
            "m = cv2.imread(sys.argv[1], cv2.IMREAD_GRAYSCALE); "
            "print(sorted(int(v) for v in np.unique(m)), m.dtype)")
    out = subprocess.run([python, "-c", code, str(path)], capture_output=True, text=True)
    return out.stdout.strip() or out.stderr.strip().splitlines()[-1]


def metrics_of(args):
    """J, P, R and Dice unless the case asks for other measures."""
    return [] if "--metrics" in args else ["--metrics", "jaccard"]


def run_affmetrics(binary, pred, gt, args, cwd):
    cmd = [binary, "score", str(pred), str(gt), "--quiet"] + metrics_of(args) + args
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    lines = [ln.rstrip() for ln in (proc.stdout + proc.stderr).splitlines()]
    keep = [ln for ln in lines if ln.strip() and not set(ln.strip()) <= {"-"}]
    return proc.returncode, keep


def show(label, status, lines, command):
    print(f"  {label}: {' '.join(command)}")
    print(f"    exit {status}")
    for ln in lines:
        print(f"    | {ln}")


def case(title, root, pred, gt, evaluator_args, affmetrics_args, opts, python=None,
         note=None):
    """Runs the evaluator (unless `evaluator_args` is None) and affmetrics
    (unless it is not given or `affmetrics_args` is None) on one case."""
    if evaluator_args is None and not opts.affmetrics:
        return
    print(f"\n== {title}")
    if note:
        print(f"  {note}")
    python = python or opts.python[0]
    if evaluator_args is not None:
        status, lines = run_evaluator(python, opts.checkout, pred.relative_to(root),
                                      gt.relative_to(root), evaluator_args, root)
        show("evaluator", status, lines,
             ["python", "eval_toolkit.py", "--pred_dir", os.path.relpath(pred, root),
              "--ann_dir", os.path.relpath(gt, root)] + evaluator_args)
    if not opts.affmetrics or affmetrics_args is None:
        return
    # One list of arguments, or several runs: a list of such lists.
    runs = affmetrics_args if affmetrics_args and isinstance(affmetrics_args[0], list) \
        else [affmetrics_args]
    for args in runs:
        status, lines = run_affmetrics(opts.affmetrics, pred.relative_to(root),
                                       gt.relative_to(root), args, root)
        show("affmetrics", status, lines,
             ["affmetrics", "score", os.path.relpath(pred, root),
              os.path.relpath(gt, root)] + metrics_of(args) + args)


def pandas_version(python):
    out = subprocess.run([python, "-c", "import pandas; print(pandas.__version__)"],
                         capture_output=True, text=True)
    return out.stdout.strip() or "not installed"


def run_cases(base, opts):
    three = ["--task", "2", "--num_classes", "3"]
    classes3 = ["--classes", "3"]
    ref = reference_jaccard(GT, PRED, 3)
    print(f"NumPy reference on these masks: J(1), J(2) = {ref[0]:.2f}, {ref[1]:.2f}")

    root = base / "gray"
    case("8-bit grayscale PNGs (the format the evaluator expects)", root,
         *write_set(root), three, classes3, opts)

    root = base / "palette"
    pred, gt = write_set(root, gt_writer=save_palette)
    case("palette PNG annotations, grayscale predictions, same ids", root, pred, gt,
         three, classes3, opts,
         note=f"palette colours 1 = (128,0,0), 2 = (0,128,0); ids written [0, 1, 2], "
              f"cv2 reads {cv2_reads(opts.python[0], gt / NAMES[0])}")

    root = base / "rgb"
    pred, gt = write_set(root, gt_writer=save_rgb)
    case("colour (RGB) PNG annotations, the palette's colours", root, pred, gt,
         three, classes3, opts,
         note=f"cv2 reads {cv2_reads(opts.python[0], gt / NAMES[0])}")

    root = base / "gray16"
    writer16 = lambda p, a: save_gray(p, a, bits=16)  # noqa: E731
    pred, gt = write_set(root, gt_writer=writer16, pred_writer=writer16)
    case("16-bit grayscale PNGs (ids 0..2)", root, pred, gt, three, classes3, opts,
         note=f"cv2 reads {cv2_reads(opts.python[0], gt / NAMES[0])}")

    root = base / "save_res"
    pred, gt = write_set(root)
    mine = root / "results.csv"
    mine.write_text("my own notes\n")
    case("--save_res False with --dest_path naming a file that exists", root, pred, gt,
         three + ["--save_res", "False", "--dest_path", "results.csv"], None, opts)
    text = mine.read_text().splitlines()
    print(f"  results.csv afterwards: {len(text)} lines, the first: {text[0][:40]}...")
    case("--save_res True without --dest_path", root, pred, gt,
         three + ["--save_res", "True"], None, opts)
    print(f"  files in the working folder afterwards: {sorted(os.listdir(root))}")

    root = base / "missing"
    case("one annotation missing", root,
         *write_set(root, gt_names=NAMES[:1], gts=GT[:1]), three, classes3, opts)

    root = base / "renamed"
    case("annotations named 0001_label.png (a dataset's convention)", root,
         *write_set(root, gt_names=["0001_label.png", "0002_label.png"]), three,
         classes3, opts)
    case("the same, affmetrics told the suffix", root, root / "pred", root / "gt",
         None, classes3 + ["--gt-suffix", "_label"], opts)

    root = base / "nested"
    nested = ["scene1/0001.png", "scene2/0001.png"]
    case("one subfolder per scene (scene1/0001.png, scene2/0001.png)", root,
         *write_set(root, gt_names=nested, pred_names=nested), three, classes3, opts)

    root = base / "size"
    small = [GT[0], GT[1][:, :4]]
    case("an annotation of another size (4x4 beside a 6x4 prediction)", root,
         *write_set(root, gts=small), three, classes3, opts)

    root = base / "ignore"
    void = [np.where(np.arange(6)[None, :] == 5, 255, g) for g in GT]
    case("annotations with a 255 'void' border (column 5)", root,
         *write_set(root, gts=void), three, [classes3, classes3 + ["--ignore-index", "255"]],
         opts)

    root = base / "default_classes"
    case("no --num_classes (its default is 8) on 3-class masks", root,
         *write_set(root), ["--task", "2"], ["--classes", "8"], opts)

    root = base / "fwb_absent_class"
    case("weighted F-beta (--task 1) with a class no annotation holds (4 classes)", root,
         *write_set(root), ["--task", "1", "--num_classes", "4"],
         ["--classes", "4", "--metrics", "fwb"], opts)

    root = base / "pandas"
    pred, gt = write_set(root)
    for python in opts.python:
        case(f"pandas {pandas_version(python)}", root, pred, gt, three, None, opts,
             python=python)


def usage_error(message):
    print(f"error: {message}", file=sys.stderr)
    sys.exit(2)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("checkout", type=Path, help="an aff-seg-eval checkout")
    parser.add_argument("--python", action="append",
                        help="interpreter with the evaluator's packages (repeatable)")
    parser.add_argument("--affmetrics", help="affmetrics binary to run on the same cases")
    parser.add_argument("--keep", type=Path, help="write the cases here and keep them")
    opts = parser.parse_args()
    opts.python = opts.python or [sys.executable]
    if not (opts.checkout / "src" / "eval_toolkit.py").is_file():
        usage_error(f"{opts.checkout} has no src/eval_toolkit.py "
                    "(not an aff-seg-eval checkout)")
    for python in opts.python:
        if not Path(python).is_file():
            usage_error(f"interpreter {python} does not exist")
    if opts.affmetrics and not Path(opts.affmetrics).is_file():
        usage_error(f"affmetrics binary {opts.affmetrics} does not exist")
    if opts.keep and os.path.lexists(opts.keep):
        usage_error(f"--keep {opts.keep} exists; name a new folder")
    opts.checkout = opts.checkout.resolve()
    if opts.affmetrics:
        opts.affmetrics = str(Path(opts.affmetrics).resolve())
    if opts.keep:
        opts.keep.mkdir(parents=True)
        run_cases(opts.keep.resolve(), opts)
    else:
        with tempfile.TemporaryDirectory(prefix="pitfalls-") as tmp:
            run_cases(Path(tmp), opts)


if __name__ == "__main__":
    main()
