"""affmetrics: exact, fast segmentation metrics for NumPy/PyTorch loops.

The numbers are those of the ``affmetrics`` command line (the same Rust
engine): per-class Jaccard index, precision, recall, Dice accumulated over a
test set (summed counts, then the ratio), and weighted F-beta (mean over the
images whose annotation holds the class). Undefined values are ``None``.

    >>> import numpy as np, affmetrics
    >>> ev = affmetrics.Evaluator(num_classes=3)
    >>> gt = np.array([[0, 1, 1], [0, 2, 2]], dtype=np.uint8)
    >>> ev.update(gt, gt, key="a")
    >>> ev.compute()["mean"]["jaccard"]
    1.0

See docs/python.md for the validation loop, DDP merges and ``score``.
"""

from __future__ import annotations

import csv as _csv
import io as _io
import os as _os
import threading as _threading
from typing import Any, Dict, Iterable, List, Optional, Sequence, Union

import numpy as _np

from . import _affmetrics
from ._affmetrics import CHOC, UMD, __version__

__all__ = [
    "Evaluator",
    "MAX_PIXELS",
    "score",
    "weighted_fbeta",
    "confusion",
    "rescale_mask",
    "occupancy",
    "read_mask",
    "UMD",
    "CHOC",
    "__version__",
]

_PER_IMAGE_INT = ("tp", "fp", "fn", "tn")
_PER_IMAGE_FLOAT = ("iou", "tpw", "fpw", "fnw", "fwb")
# The columns of a run with the boundary measures.
_PER_IMAGE_BOUNDARY = ("biou", "bf", "hd95", "assd")


#: The default pixel limit of one mask, as the CLI's ``--max-pixels``.
MAX_PIXELS = _affmetrics.DEFAULT_MAX_PIXELS
# A batch is converted at once when it is not C-contiguous uint16.
_MAX_BATCH_PIXELS = 1 << 31
_MAX_RESAMPLES = _affmetrics.MAX_RESAMPLES
_MAX_JOBS = _affmetrics.MAX_JOBS


def _array(x: Any, what: str = "mask", max_pixels: Optional[int] = MAX_PIXELS) -> Any:
    """``x`` as something NumPy reads without a copy: ndarrays as they are
    (non-native byte order converted), torch tensors moved to the CPU first
    (``np.asarray`` for the rest is done by the compiled module). Masks above
    ``max_pixels`` pixels (e.g. a broadcast view of a tiny array) are refused
    before anything is allocated."""
    mod = type(x).__module__ or ""
    if mod.startswith("torch") and hasattr(x, "detach"):
        x = x.detach().cpu().numpy()
    if not isinstance(x, _np.ndarray):
        return x
    if x.ndim >= 2 and max_pixels is not None:
        h, w = x.shape[-2], x.shape[-1]
        if h * w > max_pixels:
            raise ValueError(
                f"{what}: {w}x{h} = {h * w} pixels is above the limit of {max_pixels} "
                "(raise it with max_pixels=)"
            )
        if x.ndim == 3 and x.size > _MAX_BATCH_PIXELS:
            raise ValueError(
                f"{what}: a batch of {x.size} pixels is above {_MAX_BATCH_PIXELS}: update in smaller batches"
            )
    if x.dtype.kind in "iuf" and not x.dtype.isnative:
        x = x.astype(x.dtype.newbyteorder("="))
    return x


def _int(name: str, v: Any, lo: int, hi: int, none_ok: bool = True) -> Any:
    """``v`` checked to be an integer in ``lo..=hi`` (or ``None``)."""
    if v is None and none_ok:
        return None
    if isinstance(v, bool) or not isinstance(v, (int, _np.integer)):
        raise TypeError(f"{name} must be an integer, not {type(v).__name__}")
    if not lo <= int(v) <= hi:
        raise ValueError(f"{name}={v} is outside {lo}..={hi}")
    return int(v)


def _real(name: str, v: Any) -> float:
    """``v`` checked to be a real number (``True`` is not ``beta=1``)."""
    if isinstance(v, bool) or not isinstance(v, (int, float, _np.integer, _np.floating)):
        raise TypeError(f"{name} must be a number, not {type(v).__name__}")
    return float(v)


def _label(name: str, v: Any) -> Any:
    return _int(name, v, 0, 65535)


class _Unset:
    """The type of the default of ``background=``: not given, so the
    preset's background (none for cityscapes and ade20k), else class 0 — as
    the CLI without ``--background``. Distinct from ``0`` and from ``None``
    (no background)."""

    def __repr__(self) -> str:
        return "<preset's, else 0>"


_UNSET = _Unset()


def _background(v: Any) -> Dict[str, Any]:
    """The native ``background`` / ``background_default`` arguments."""
    if v is _UNSET:
        return {"background": None, "background_default": True}
    return {"background": _label("background", v), "background_default": False}


def _label_map(label_map: Any, label_map_on: Any, label_map_strict: Any, reduce_zero_label: Any) -> Dict[str, Any]:
    """The native label-convention arguments: ``label_map`` a dict
    ``{from: to}`` (ids in 0..=65535) or a path to a map file in the CLI's
    formats (CSV ``from,to`` rows, or JSON)."""
    for name, flag in (("label_map_strict", label_map_strict), ("reduce_zero_label", reduce_zero_label)):
        if not isinstance(flag, (bool, _np.bool_)):
            raise TypeError(f"{name} must be True or False, not {type(flag).__name__}")
    if not isinstance(label_map_on, str):
        raise TypeError(f"label_map_on must be 'gt', 'pred' or 'both', not {type(label_map_on).__name__}")
    out: Dict[str, Any] = {
        "label_map_on": label_map_on,
        "label_map_strict": bool(label_map_strict),
        "reduce_zero_label": bool(reduce_zero_label),
    }
    if label_map is None:
        return out
    if isinstance(label_map, dict):
        out["label_map"] = [
            (_label(f"label_map key {k!r}", k), _label(f"label_map[{k!r}]", v)) for k, v in label_map.items()
        ]
    elif isinstance(label_map, (str, _os.PathLike)):
        out["label_map_file"] = _os.fspath(label_map)
    else:
        raise TypeError(
            f"label_map takes a dict {{from: to}} or a path to a map file, not {type(label_map).__name__}"
        )
    return out


def _boundary(boundary_ratio: Any, boundary_px: Any, spacing: Any, bf_tolerance: Any) -> Dict[str, Any]:
    """The native boundary arguments of ``Evaluator`` and ``score()``, their
    types checked here (a real number, an integer, two numbers); the values
    are checked by the library as ``--boundary-ratio``, ``--boundary-px``,
    ``--spacing`` and ``--bf-tolerance`` are, the errors naming the keyword."""
    return {
        "boundary_ratio": None if boundary_ratio is None else _real("boundary_ratio", boundary_ratio),
        "boundary_px": _int("boundary_px", boundary_px, 0, (1 << 32) - 1),
        "spacing": None if spacing is None else [_real("spacing[]", v) for v in spacing],
        "bf_tolerance": None if bf_tolerance is None else _real("bf_tolerance", bf_tolerance),
    }


def _names(class_names: Any) -> Optional[List[str]]:
    if class_names is None:
        return None
    if isinstance(class_names, str):
        raise TypeError("class_names takes a list of names, not one string")
    return list(class_names)


def _path(name: str, value: Any) -> Optional[str]:
    """A path argument (an input or an output file) as text (``None``
    stays ``None``)."""
    if value is None:
        return None
    if isinstance(value, (str, _os.PathLike)):
        return _os.fspath(value)
    raise TypeError(f"{name} takes a path (str or os.PathLike), not {type(value).__name__}")


def _mean_classes(items: Any) -> Optional[List[Union[int, str]]]:
    """The items of ``mean_classes=``: class ids (ints; one id alone too) or
    names / ``"id:N"`` / ``"name:TEXT"`` text, resolved by the compiled
    module as ``--mean-classes``. One string is refused: ``"1,2"`` could be
    one name or two items."""
    if items is None:
        return None
    if isinstance(items, str):
        raise TypeError("mean_classes takes a list of class ids or names, not one string")
    if isinstance(items, (int, _np.integer)) and not isinstance(items, bool):
        items = [items]
    out: List[Union[int, str]] = []
    for item in items:
        if isinstance(item, str):
            out.append(item)
        else:
            out.append(_label(f"mean_classes item {item!r}", item))
    return out


def _as_items(ids: Optional[List[Union[int, str]]]) -> Optional[List[str]]:
    """Mean-class items as ``--mean-classes`` text: an int is ``"id:N"``."""
    if ids is None:
        return None
    return [f"id:{i}" if isinstance(i, int) else i for i in ids]


def _spec(name: str, value: Any) -> Optional[str]:
    if value is None or isinstance(value, str):
        return value
    raise TypeError(f"{name} must be a string such as 'dir:1' or 'regex:^(.+)_[0-9]+$', not {type(value).__name__}")


def _resamples(bootstrap: Any) -> Optional[int]:
    if bootstrap is None:
        return None
    return _int("bootstrap", bootstrap, 100, _MAX_RESAMPLES)


def _key(k: Any) -> str:
    """A key as text: 0-d tensors and NumPy scalars by value (``3``, not ``tensor(3)``)."""
    if isinstance(k, str):
        return k
    if hasattr(k, "item"):
        k = k.item()
    return str(k)


def _measure_names(metrics: Union[str, Sequence[str]]) -> List[str]:
    """The names of a ``metrics=`` value (a comma-separated string or a
    list), for the library to read as ``--metrics`` reads them."""
    items = [metrics] if isinstance(metrics, str) else list(metrics)
    return [part for m in items for part in str(m).split(",")]


def _parse_per_image(text: str) -> List[Dict[str, Any]]:
    rows = []
    for row in _csv.DictReader(_io.StringIO(text)):
        out: Dict[str, Any] = {"image": row["image"], "class": row["class"]}
        for k in _PER_IMAGE_INT:
            out[k] = int(row[k]) if row[k] != "" else None
        for k in _PER_IMAGE_FLOAT:
            out[k] = float(row[k]) if row[k] != "" else None
        for k in _PER_IMAGE_BOUNDARY:
            if k in row:
                out[k] = float(row[k]) if row[k] != "" else None
        rows.append(out)
    return rows


def _as_frame(rows: List[Dict[str, Any]]) -> Any:
    try:
        import pandas as pd  # type: ignore[import-not-found, import-untyped, unused-ignore]
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("as_frame=True needs pandas (pip install pandas)") from e
    columns = ["image", "class", *_PER_IMAGE_INT, *_PER_IMAGE_FLOAT]
    if rows and "biou" in rows[0]:
        columns.extend(_PER_IMAGE_BOUNDARY)
    return pd.DataFrame(rows, columns=columns)


class Evaluator:
    """Accumulates per-pair measures over a test set, exactly as
    ``affmetrics score`` does over two folders.

    Classes: ``num_classes=N``, ``class_names=[...]``,
    ``class_names_file=PATH`` (one name per line, or a JSON list) or
    ``preset="umd"|"choc"|"cityscapes"|"ade20k"``;
    ``background`` (when not given: the preset's, else 0, left out of the means as by ``affmetrics
    score``; ``None``: every class counts in the means, as torchmetrics and
    mmseg average; ``compute()["mean_classes"]`` lists the classes a mean covers),
    ``ignore_index`` (annotation pixels that count nowhere, e.g. 255; when
    not given, the preset's), ``mean_classes=[...]`` (the classes the means
    are over, in place of all but the background: ids, names, ``"id:N"`` or
    ``"name:TEXT"``; a bare text that is an id and another class's name is
    refused). Label conventions, applied to every pair as
    it is added, as :func:`score` applies them to files: ``label_map=``,
    ``label_map_on=``, ``label_map_strict=``, ``reduce_zero_label=`` (the
    ``"ade20k"`` preset implies it); a side they rewrite may hold any id in
    0..=65535.
    ``metrics``: ``--metrics``' names, a list or a comma-separated string:
    ``"all"`` (default), ``"jaccard"``, ``"fwb"``, ``"none"``; with
    ``"boundary"`` among them (``["all", "boundary"]``) each pair's
    boundary measures too (Boundary IoU, boundary F, HD95, ASSD), as
    ``score --metrics all,boundary`` computes them (``"boundary-iou"``:
    Boundary IoU alone), set by
    ``boundary_ratio=`` or ``boundary_px=`` (the band width; 0.02 of the
    diagonal by default), ``spacing=[sy, sx]`` (the pixel size of the
    distances) and ``bf_tolerance=`` (a fraction of the diagonal below 1, or
    whole pixels), with the checks and meaning of :func:`score`'s keywords.
    ``keep_per_image`` keeps each pair's counts (a few hundred bytes per pair,
    never masks) for :meth:`per_image` and the bootstrap.
    """

    def __init__(
        self,
        num_classes: Optional[int] = None,
        *,
        class_names: Optional[Sequence[str]] = None,
        class_names_file: Union[str, "_os.PathLike[str]", None] = None,
        preset: Optional[str] = None,
        background: Union[int, None, _Unset] = _UNSET,
        ignore_index: Optional[int] = None,
        mean_classes: Optional[Sequence[Union[int, str]]] = None,
        label_map: Union[Dict[int, int], str, "_os.PathLike[str]", None] = None,
        label_map_on: str = "gt",
        label_map_strict: bool = False,
        reduce_zero_label: bool = False,
        metrics: Union[str, Sequence[str]] = "all",
        boundary_ratio: Optional[float] = None,
        boundary_px: Optional[int] = None,
        spacing: Optional[Sequence[float]] = None,
        bf_tolerance: Optional[float] = None,
        beta: float = 1.0,
        fwb_legacy_beta: bool = False,
        keep_per_image: bool = True,
        max_pixels: int = MAX_PIXELS,
    ) -> None:
        self._lock = _threading.RLock()
        self._max_pixels = _int("max_pixels", max_pixels, 1, 1 << 62)
        self._inner = _affmetrics._Evaluator(
            num_classes=_int("num_classes", num_classes, 0, 1 << 62),
            class_names=_names(class_names),
            class_names_file=_path("class_names_file", class_names_file),
            preset=preset,
            ignore_index=_label("ignore_index", ignore_index),
            mean_classes=_mean_classes(mean_classes),
            metrics=_measure_names(metrics),
            **_background(background),
            **_label_map(label_map, label_map_on, label_map_strict, reduce_zero_label),
            **_boundary(boundary_ratio, boundary_px, spacing, bf_tolerance),
            beta=_real("beta", beta),
            fwb_legacy_beta=fwb_legacy_beta,
            keep_per_image=keep_per_image,
        )

    # -- accumulating -------------------------------------------------------
    def update(
        self,
        pred: Any,
        gt: Any,
        key: Union[str, Sequence[str], None] = None,
        *,
        keys: Optional[Sequence[str]] = None,
        argmax: bool = False,
    ) -> None:
        """Adds one ``(H, W)`` pair, or a ``(N, H, W)`` batch (measured in
        parallel; give ``keys=[...]``, or a list as ``key``). Any integer
        dtype; ``uint16`` C-contiguous arrays are read without a copy. An
        invalid pair raises ``ValueError`` and nothing of the call is added.

        ``argmax=True``: ``pred`` is float scores (logits or probabilities,
        ``float32`` or ``float64``) of shape ``(C, H, W)`` for one pair or
        ``(N, C, H, W)`` for a batch, one channel per class; the labels are
        their argmax over ``C`` exactly as ``numpy.argmax(pred, axis=-3)``
        gives it (ties to the lowest index; a NaN counts as the maximum, the
        first NaN of a pixel wins), computed in parallel without the GIL and
        without a copy of the scores. Float predictions without it are
        refused, never rounded."""
        if not isinstance(argmax, (bool, _np.bool_)):
            raise TypeError(f"argmax must be True or False, not {type(argmax).__name__}")
        if key is not None and not isinstance(key, str):
            if isinstance(key, (list, tuple)) or getattr(key, "ndim", 0) > 0:
                keys, key = key, None
            else:
                key = _key(key)
        if isinstance(keys, str):
            raise TypeError("keys= takes a list of keys (one per pair of the batch); key= takes one")
        if keys is not None:
            keys = [_key(k) for k in keys]
        pred = _array(pred, "prediction", self._max_pixels)
        gt = _array(gt, "annotation", self._max_pixels)
        if argmax and isinstance(pred, _np.ndarray) and pred.ndim == 4:
            labels = pred.shape[0] * pred.shape[2] * pred.shape[3]
            if labels > _MAX_BATCH_PIXELS:
                raise ValueError(
                    f"prediction: a batch of {labels} pixels is above {_MAX_BATCH_PIXELS}: update in smaller batches"
                )
        with self._lock:
            self._inner.update(pred, gt, key=key, keys=keys, argmax=bool(argmax))

    step = update

    def compute(
        self,
        *,
        bootstrap: Optional[int] = None,
        seed: int = 0,
        level: float = 0.95,
        group_by: Optional[str] = None,
        average: str = "dataset",
        undefined_as: str = "skip",
    ) -> Dict[str, Any]:
        """The summary: the schema of ``affmetrics score --json`` (fractions in
        [0, 1], ``None`` where undefined; ``frequency_weighted_jaccard`` and
        ``micro_jaccard`` included), plus ``mean_classes``: the ids of
        the classes the means are over (all but ``background``).
        ``average="images"`` or ``"both"`` adds ``mean_over_images`` (the
        mean of the per-image J, P, R, Dice over the images where each is
        defined) to every class and to the mean, as ``score --average
        images|both --json`` does; ``"dataset"`` (default) leaves it out.
        ``bootstrap=B`` adds percentile
        intervals (``jaccard_ci``: ``[lo, hi]``, ...) from ``B`` resamples of
        the images, as ``score --bootstrap B --seed S`` does; with
        ``group_by="dir:N"`` or ``"regex:PATTERN"`` (``--group-by``) the
        resamples draw whole groups of keys (the frames of one video) and
        ``doc["bootstrap"]`` says ``resampling_unit`` and ``groups``.
        ``undefined_as="zero"`` counts an undefined precision or recall of a
        class annotated or predicted somewhere as 0 in the dataset means, as
        torchmetrics' ``zero_division=0`` and ``score --undefined-as zero``
        do (not with ``bootstrap=`` or the means over images); ``"skip"``
        (default) leaves it undefined and out of the means."""
        bootstrap = _resamples(bootstrap)
        seed = _int("seed", seed, 0, (1 << 64) - 1, none_ok=False)
        level = _real("level", level)
        if not 0.0 < level < 1.0:
            # Checked without bootstrap= too: a wrong level is never ignored.
            raise ValueError(f"level={level} must lie strictly between 0 and 1 (e.g. 0.95)")
        group_by = _spec("group_by", group_by)
        if not isinstance(average, str):
            raise TypeError(f"average must be 'dataset', 'images' or 'both', not {type(average).__name__}")
        if not isinstance(undefined_as, str):
            raise TypeError(f"undefined_as must be 'skip' or 'zero', not {type(undefined_as).__name__}")
        with self._lock:
            return self._inner.compute(
                bootstrap=bootstrap,
                seed=seed,
                level=level,
                group_by=group_by,
                average=average,
                undefined_as=undefined_as,
            )

    def confusion_matrix(self, normalize: Optional[str] = None) -> Any:
        """The set's confusion matrix, exactly as ``score --confusion`` writes
        it: row ``g`` the pixels annotated ``g``, column ``p`` those predicted
        ``p``, and, when an ignore id is set, a last column of the pixels
        predicted as the ignore id (pixels annotated with it count nowhere).
        An ``int64`` ndarray of counts; ``normalize="gt"`` divides each row by
        its sum (the diagonal is the recall), ``"pred"`` each column (the
        precision), as ``--confusion-normalize``: ``float64``, NaN where the
        row or column holds no pixel (the CLI's empty cell)."""
        if normalize is not None and not isinstance(normalize, str):
            raise TypeError(f"normalize must be None, 'gt' or 'pred', not {type(normalize).__name__}")
        with self._lock:
            return self._inner.confusion_matrix(normalize=normalize)

    get_results = compute

    def per_image(self, as_frame: bool = False) -> Any:
        """One row per pair and class, as the tidy CSV of ``score --per-image``:
        ``image, class, tp, fp, fn, tn, iou, tpw, fpw, fnw, fwb`` and, with
        the boundary measures, ``biou, bf, hd95, assd`` (``None`` where
        undefined). A ``pandas.DataFrame`` with ``as_frame=True``."""
        rows = _parse_per_image(self.per_image_csv())
        return _as_frame(rows) if as_frame else rows

    def per_image_csv(self) -> str:
        """The tidy per-image CSV text, byte for byte what ``score --per-image`` writes."""
        with self._lock:
            return self._inner.per_image_csv()

    def reset(self) -> None:
        """Forgets every pair counted; the settings stay."""
        with self._lock:
            self._inner.reset()

    # -- merging ------------------------------------------------------------
    def merge(self, other: "Evaluator") -> "Evaluator":
        """Adds what ``other`` counted (exact: the result equals one evaluator
        that saw every pair). Returns ``self``."""
        if not isinstance(other, Evaluator):
            raise TypeError(f"can only merge an Evaluator, not {type(other).__name__}")
        if other is self:
            raise ValueError("cannot merge an evaluator with itself: every pair would count twice")
        # Both locked, in a fixed order, so that two threads merging the two
        # ways cannot deadlock.
        first, second = sorted((self, other), key=id)
        with first._lock, second._lock:
            self._inner.merge(other._inner)
        return self

    @classmethod
    def merged(cls, evaluators: Iterable["Evaluator"]) -> "Evaluator":
        """A new evaluator holding everything the given ones counted (e.g. the
        list ``torch.distributed.all_gather_object`` returns); none is changed."""
        evs = list(evaluators)
        if not evs:
            raise ValueError("merged() needs at least one evaluator")
        seen = set()
        for i, ev in enumerate(evs):
            if not isinstance(ev, Evaluator):
                raise TypeError(f"can only merge Evaluators, not {type(ev).__name__}")
            if id(ev) in seen:
                raise ValueError(
                    f"evaluators[{i}] is an evaluator listed earlier: merging it again would count its pairs twice"
                )
            seen.add(id(ev))
        total = cls.__new__(cls)
        total.__setstate__(evs[0].__getstate__())
        for ev in evs[1:]:
            total.merge(ev)
        return total

    def __getstate__(self) -> Dict[str, Any]:
        with self._lock:
            return {"state": self._inner.state(), "max_pixels": self._max_pixels}

    def __setstate__(self, state: Dict[str, Any]) -> None:
        if not isinstance(state, dict) or not isinstance(state.get("state"), bytes):
            raise ValueError(
                "not an affmetrics evaluator state: expected the dict Evaluator.__getstate__ makes "
                "({'state': bytes, 'max_pixels': int})"
            )
        self._lock = _threading.RLock()
        self._max_pixels = _int("max_pixels", state.get("max_pixels", MAX_PIXELS), 1, 1 << 62)
        self._inner = _affmetrics._Evaluator.from_state(state["state"])

    # -- introspection ------------------------------------------------------
    @property
    def num_images(self) -> int:
        """Number of pairs counted."""
        return self._inner.num_images

    @property
    def class_names(self) -> List[str]:
        """The class names, in id order."""
        return self._inner.class_names

    def __len__(self) -> int:
        return self._inner.num_images

    def __repr__(self) -> str:
        names = self._inner.class_names
        return f"Evaluator({len(names)} classes, {self._inner.num_images} images)"


def _text(name: str, v: Any, example: str) -> Optional[str]:
    """A string keyword (e.g. ``shard="2/4"``), or ``None``."""
    if v is None:
        return None
    return _word(name, v, example)


def _word(name: str, v: Any, example: str) -> str:
    """A string keyword that has no ``None`` (e.g. ``average="images"``)."""
    if isinstance(v, str):
        return v
    raise TypeError(f"{name} must be a string such as {example!r}, not {type(v).__name__}")


def _bin_edges(v: Any) -> Optional[str]:
    """``occupancy_bins=``: ``"0,1,5,100"`` or a list of numbers."""
    if v is None or isinstance(v, str):
        return v
    return ",".join(repr(_real("occupancy_bins[]", e)) for e in v)


def _parse_score_rows(text: str) -> List[Dict[str, Any]]:
    """The rows of ``--per-image``: ints for the counts, floats (or
    ``None``) for every measure column, the boundary ones included."""
    rows = []
    for row in _csv.DictReader(_io.StringIO(text)):
        out: Dict[str, Any] = {}
        for k, v in row.items():
            if k in ("image", "class"):
                out[k] = v
            elif k in _PER_IMAGE_INT:
                out[k] = int(v) if v != "" else None
            else:
                out[k] = float(v) if v != "" else None
        rows.append(out)
    return rows


def score(
    pred_dir: Union[str, "_os.PathLike[str]"],
    gt_dir: Union[str, "_os.PathLike[str]"],
    *,
    num_classes: Optional[int] = None,
    class_names: Optional[Sequence[str]] = None,
    class_names_file: Union[str, "_os.PathLike[str]", None] = None,
    preset: Optional[str] = None,
    background: Union[int, None, _Unset] = _UNSET,
    ignore_index: Optional[int] = None,
    mean_classes: Union[Sequence[Union[int, str]], None] = None,
    label_map: Union[Dict[int, int], str, "_os.PathLike[str]", None] = None,
    label_map_on: str = "gt",
    label_map_strict: bool = False,
    reduce_zero_label: bool = False,
    pred_suffix: Optional[str] = None,
    gt_suffix: Optional[str] = None,
    allow_missing: bool = False,
    hidden: bool = False,
    metrics: Union[str, Sequence[str]] = "all",
    boundary_ratio: Optional[float] = None,
    boundary_px: Optional[int] = None,
    spacing: Optional[Sequence[float]] = None,
    bf_tolerance: Optional[float] = None,
    beta: float = 1.0,
    fwb_legacy_beta: bool = False,
    jobs: int = 0,
    bootstrap: Optional[int] = None,
    seed: int = 0,
    ci: float = 0.95,
    level: Optional[float] = None,
    max_pixels: Optional[int] = None,
    per_image: Union[bool, str, "_os.PathLike[str]"] = False,
    per_image_legacy: Union[str, "_os.PathLike[str]", None] = None,
    shard: Optional[str] = None,
    save_state: Union[str, "_os.PathLike[str]", None] = None,
    group_by: Optional[str] = None,
    occupancy_bins: Union[str, Sequence[float], None] = None,
    object_classes: Optional[Sequence[int]] = None,
    bins_csv: Union[str, "_os.PathLike[str]", None] = None,
    worst: Optional[int] = None,
    average: str = "dataset",
    undefined_as: str = "skip",
    confusion: Union[str, "_os.PathLike[str]", None] = None,
    confusion_normalize: str = "none",
) -> Any:
    """Scores two folders of masks as ``affmetrics score PRED GT --json`` does
    and returns the summary document. Every keyword is the ``score`` option
    of the same name (``--gt-suffix`` is ``gt_suffix=``) with the same
    meaning and the same checks; docs/python.md lists them.

    Files: ``per_image="rows.csv"``, ``per_image_legacy=``, ``save_state=``,
    ``bins_csv=``, ``confusion="m.csv"|"m.json"`` write what the options
    write, checked before any work (never onto an input, also through a
    link) and committed together once everything succeeded: a failed run
    leaves no file. ``per_image=True`` instead returns ``(summary, rows)``,
    the rows of ``--per-image`` as dicts.

    Classes: ``num_classes=``, ``class_names=``, ``class_names_file=`` or
    ``preset="umd"|"choc"|"cityscapes"|"ade20k"``; ``background=None``
    counts every class in the means; ``mean_classes=[1, "cut"]`` (ids or
    names). Label conventions: ``label_map=`` (a dict ``{from: to}`` or a
    map file), ``label_map_on="gt"|"pred"|"both"``, ``label_map_strict=``,
    ``reduce_zero_label=`` (needs ``ignore_index=``). ``metrics="all"``,
    ``"jaccard"``, ``"fwb"``, ``"none"``, with ``"boundary"`` (or
    ``"boundary-iou"``, Boundary IoU alone) added (``"all,boundary"`` or a
    list). ``bootstrap=1000, seed=1, ci=0.95``
    (``level=`` is another name of ``ci``), ``group_by="dir:1"``;
    ``shard="2/4"``; ``worst=10`` (the JSON's ``worst``);
    ``occupancy_bins="0,1,5,100"`` (or a list), ``object_classes=``;
    ``average="dataset"|"images"|"both"``, ``undefined_as="skip"|"zero"``.
    ``jobs=0`` uses every core."""
    if level is not None and ci != 0.95:
        raise ValueError("ci= and level= are one setting (the confidence level): give one of them")
    kwargs: Dict[str, Any] = {}
    if max_pixels is not None:
        kwargs["max_pixels"] = _int("max_pixels", max_pixels, 0, 1 << 62)
    if isinstance(per_image, bool):
        kwargs["per_image_rows"] = per_image
    else:
        kwargs["per_image"] = _path("per_image", per_image)
    doc, text = _affmetrics.score(
        _os.fspath(pred_dir),
        _os.fspath(gt_dir),
        num_classes=_int("num_classes", num_classes, 0, 1 << 62),
        class_names=_names(class_names),
        class_names_file=_path("class_names_file", class_names_file),
        preset=preset,
        ignore_index=_label("ignore_index", ignore_index),
        mean_classes=_as_items(_mean_classes(mean_classes)),
        pred_suffix=pred_suffix,
        gt_suffix=gt_suffix,
        allow_missing=allow_missing,
        hidden=hidden,
        **_boundary(boundary_ratio, boundary_px, spacing, bf_tolerance),
        beta=_real("beta", beta),
        fwb_legacy_beta=fwb_legacy_beta,
        jobs=_int("jobs", jobs, 0, _MAX_JOBS, none_ok=False),
        bootstrap=_resamples(bootstrap),
        seed=_int("seed", seed, 0, (1 << 64) - 1, none_ok=False),
        level=_real("ci", ci if level is None else level),
        per_image_legacy=_path("per_image_legacy", per_image_legacy),
        shard=_text("shard", shard, "2/4"),
        save_state=_path("save_state", save_state),
        group_by=_spec("group_by", group_by),
        occupancy_bins=_bin_edges(occupancy_bins),
        object_classes=[_label("object_classes[]", c) for c in object_classes] if object_classes is not None else None,
        bins_csv=_path("bins_csv", bins_csv),
        worst=_int("worst", worst, 0, 1 << 62),
        average=_word("average", average, "images"),
        undefined_as=_word("undefined_as", undefined_as, "zero"),
        confusion=_path("confusion", confusion),
        confusion_normalize=_word("confusion_normalize", confusion_normalize, "gt"),
        metrics=_measure_names(metrics),
        **_background(background),
        **_label_map(label_map, label_map_on, label_map_strict, reduce_zero_label),
        **kwargs,
    )
    if per_image is True and text is not None:
        return doc, _parse_score_rows(text)
    return doc


def weighted_fbeta(pred: Any, gt: Any, beta: float = 1.0, *, fwb_legacy_beta: bool = False) -> Optional[float]:
    """Weighted F-beta (Margolin et al. 2014, docs/metrics.md §2) of one class
    given as two boolean (or integer 0/1) ``(H, W)`` masks; ``None`` when the
    annotation has no pixel of the class. Any other value is a ``ValueError``
    (a label mask is not binarised): for class ``c`` of label masks pass
    ``pred == c, gt == c``."""
    return _affmetrics.weighted_fbeta(
        _array(pred, "prediction"),
        _array(gt, "annotation"),
        beta=_real("beta", beta),
        fwb_legacy_beta=fwb_legacy_beta,
    )


def confusion(pred: Any, gt: Any, num_classes: int, *, ignore_index: Optional[int] = None) -> Any:
    """The int64 confusion matrix of one pair: rows = annotation, columns =
    prediction, ``(C, C)``. Labels must be ``< num_classes`` or the ignore
    id: annotation pixels holding it count nowhere; with ``ignore_index`` the
    matrix is ``(C, C + 1)``, the last column counting annotated pixels
    predicted as the ignore id (false negatives predicting no class, as the
    Evaluator counts them), so every row sums to the class's pixels."""
    return _affmetrics.confusion(
        _array(pred, "prediction"),
        _array(gt, "annotation"),
        _int("num_classes", num_classes, 0, 1 << 62, none_ok=False),
        ignore_index=_label("ignore_index", ignore_index),
    )


def rescale_mask(mask: Any, factor: Union[str, float], *, pad_label: int = 0) -> Any:
    """A label mask rescaled by an exact rational factor (``"2/3"``, ``"0.5"``,
    ``2``), as ``affmetrics rescale`` does: zoom-out shrinks the content and
    pads with ``pad_label`` to the original size, zoom-in enlarges and crops
    the centre; nearest neighbour, so no new label appears. The result has
    the input's integer dtype."""
    pad_label = _label("pad_label", pad_label)
    mask = _array(mask)
    arr = _np.asarray(mask)
    out = _affmetrics.rescale_mask(arr, str(factor), pad_label=pad_label)
    if arr.dtype.kind in "iu" and arr.dtype != out.dtype and pad_label <= _np.iinfo(arr.dtype).max:
        out = out.astype(arr.dtype)
    return out


def occupancy(
    mask: Any,
    object_classes: Optional[Sequence[int]] = None,
    *,
    background: Optional[int] = 0,
    ignore_index: Optional[int] = None,
) -> Optional[float]:
    """Object occupancy in percent: the share of pixels whose class is in
    ``object_classes`` (default: every class but the background and the
    ignore id); ``None`` for an empty mask."""
    return _affmetrics.occupancy(
        _array(mask),
        [_label("object_classes[]", c) for c in object_classes] if object_classes is not None else None,
        background=_label("background", background),
        ignore_index=_label("ignore_index", ignore_index),
    )


def read_mask(path: Union[str, "_os.PathLike[str]"], *, max_pixels: Optional[int] = None) -> Any:
    """A label mask file (PNG: 8/16-bit gray or palette indices; 2-D NPY) as
    a ``uint16`` array, read as ``affmetrics score`` reads it (colour PNGs
    are refused)."""
    if max_pixels is None:
        return _affmetrics.read_mask(_os.fspath(path))
    return _affmetrics.read_mask(_os.fspath(path), max_pixels=max_pixels)


def __dir__() -> List[str]:
    # `dir(affmetrics)` lists the public names, not the helpers and typing
    # names this module imports (PEP 562).
    return sorted(__all__)
