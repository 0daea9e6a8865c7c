"""Salient-object measures of soft maps, exact to PySODMetrics, as a drop-in.

One ``Evaluator`` replaces PySODMetrics' ``MAE``, ``Smeasure``, ``Emeasure``,
``Fmeasure`` and ``WeightedFmeasure``: ``step(pred, gt)`` per image (or an
``(N, H, W)`` batch, measured in parallel with the GIL released), and
``get_results()`` returns their dictionaries merged, with the same keys,
shapes and curve order::

    >>> import numpy as np
    >>> from affmetrics.sod import Evaluator
    >>> ev = Evaluator()
    >>> gt = np.array([[0, 255], [255, 255]], dtype=np.uint8)
    >>> ev.step(gt, gt)
    >>> res = ev.get_results()
    >>> float(res["mae"]), res["fm"]["curve"].shape
    (0.0, (256,))

``compute()`` gives the document of ``affmetrics sod --format json`` (without
the file fingerprint). Evaluators pickle and merge exactly. See docs/sod.md.
"""

from __future__ import annotations

import json as _json
from typing import Any, Dict, Iterable, Optional

import numpy as _np

from . import _affmetrics

__all__ = ["Evaluator"]

_EMPTY_GT = ("zero", "skip")


def _array(x: Any) -> _np.ndarray:
    """A NumPy array of a NumPy array, a torch tensor or a nested list."""
    if hasattr(x, "detach") and hasattr(x, "cpu"):
        x = x.detach().cpu().numpy()
    return _np.ascontiguousarray(_np.asarray(x))


class Evaluator:
    """Accumulates PySODMetrics' five measures over soft maps.

    Args:
        gt_threshold: annotation foreground above this value on the 8-bit
            scale (PySODMetrics' ``gt > 128``).
        normalize: min-max normalise each prediction unless constant
            (PySODMetrics' ``prepare_data``); ``False`` uses it as given.
        wfm_empty_gt: ``"zero"`` counts an empty annotation's weighted
            F-measure as 0 (PySODMetrics); ``"skip"`` leaves it out.

    Predictions: ``uint8`` (divided by 255), ``uint16`` (by 65535), ``bool``
    or float arrays in [0, 1]. Annotations: ``bool``, ``uint8``, ``uint16``,
    float or other integer arrays.
    """

    def __init__(self, gt_threshold: int = 128, normalize: bool = True, wfm_empty_gt: str = "zero"):
        if wfm_empty_gt not in _EMPTY_GT:
            raise ValueError(f"wfm_empty_gt must be 'zero' or 'skip', not {wfm_empty_gt!r}")
        if not isinstance(gt_threshold, (int, _np.integer)) or not 0 <= int(gt_threshold) <= 255:
            raise ValueError(f"gt_threshold must be an integer in 0..255, not {gt_threshold!r}")
        self._core = _affmetrics._SodEvaluator(int(gt_threshold), bool(normalize), wfm_empty_gt == "skip")

    def step(self, pred: Any, gt: Any, normalize: Optional[bool] = None) -> None:
        """Adds one ``(H, W)`` pair or an ``(N, H, W)`` batch.

        ``normalize`` (PySODMetrics' argument) overrides the evaluator's
        setting for this call.
        """
        p, g = _array(pred), _array(gt)
        if g.dtype.kind in "iu" and g.dtype not in (_np.uint8, _np.uint16):
            g = g > int(self._options()["gt_threshold"])
        self._core.step(p, g, None if normalize is None else bool(normalize))

    def _options(self) -> Dict[str, Any]:
        return _json.loads(self._core.options_json())

    @property
    def images(self) -> int:
        """Images added so far."""
        return int(self._core.images())

    def _summary(self) -> Dict[str, Any]:
        text = self._core.summary_json()
        if text is None:
            raise ValueError("no image was added: call step(pred, gt) first")
        return _json.loads(text)

    def get_results(self) -> Dict[str, Any]:
        """PySODMetrics' ``get_results()`` of its five measures, merged:
        ``{"fm": {"adp", "curve"}, "pr": {"p", "r"}, "em": {"adp", "curve"},
        "sm", "wfm", "mae"}``; curves are arrays of 256 from threshold 255
        down to 0, as PySODMetrics orders them."""
        s = self._summary()
        c = s["curves"]
        curve = lambda k: _np.array(c[k][::-1], dtype=_np.float64)  # noqa: E731
        f64 = _np.float64
        wfm = s["wfmeasure"]
        return {
            "fm": {"adp": f64(s["fmeasure"]["adaptive"]), "curve": curve("fmeasure")},
            "pr": {"p": curve("precision"), "r": curve("recall")},
            "em": {"adp": f64(s["emeasure"]["adaptive"]), "curve": curve("emeasure")},
            "sm": f64(s["smeasure"]),
            "wfm": f64("nan") if wfm is None else f64(wfm),
            "mae": f64(s["mae"]),
        }

    def compute(self) -> Dict[str, Any]:
        """The ``affmetrics sod --format json`` document: ``mae``,
        ``smeasure``, ``wfmeasure`` (``None`` when no image is left),
        ``fmeasure``/``emeasure`` ``{adaptive, mean, max}``, ``images`` and
        ``config``."""
        s = self._summary()
        o = self._options()
        return {
            "mae": s["mae"],
            "smeasure": s["smeasure"],
            "wfmeasure": s["wfmeasure"],
            "fmeasure": dict(s["fmeasure"]),
            "emeasure": dict(s["emeasure"]),
            "images": s["images"],
            "config": {
                "gt_threshold": o["gt_threshold"],
                "normalize": o["normalize"],
                "alpha": o["alpha"],
                "fm_beta2": o["fm_beta2"],
                "wfm_beta": o["wfm_beta"],
                "wfm_empty_gt": "skip" if o["wfm_skip_empty"] else "zero",
            },
        }

    def merge(self, other: "Evaluator") -> None:
        """Adds everything ``other`` holds (exact; the options must agree)."""
        self._core.merge(other._core)

    @classmethod
    def merged(cls, evaluators: Iterable["Evaluator"]) -> "Evaluator":
        """A new evaluator holding every one of ``evaluators`` (e.g. the
        ranks of a DDP run, after ``all_gather_object``)."""
        evs = list(evaluators)
        if not evs:
            raise ValueError("merged() needs at least one evaluator")
        out = cls.__new__(cls)
        out._core = _affmetrics._SodEvaluator.from_state(evs[0]._core.state())
        for e in evs[1:]:
            out.merge(e)
        return out

    def __getstate__(self) -> bytes:
        return bytes(self._core.state())

    def __setstate__(self, state: bytes) -> None:
        self._core = _affmetrics._SodEvaluator.from_state(state)
