"""Type stubs of the compiled module (affmetrics._affmetrics). Use the
wrappers in `affmetrics` (same names without the leading underscore)."""

from os import PathLike
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union, final


import numpy as np
import numpy.typing as npt

__all__ = [
    "__version__",
    "UMD",
    "CHOC",
    "MAX_JOBS",
    "MAX_RESAMPLES",
    "DEFAULT_MAX_PIXELS",
    "_Evaluator",
    "_SodEvaluator",
    "confusion",
    "weighted_fbeta",
    "rescale_mask",
    "occupancy",
    "score",
    "read_mask",
    "_panic_for_tests",
]
__version__: str
UMD: List[str]
CHOC: List[str]
MAX_JOBS: int
MAX_RESAMPLES: int
DEFAULT_MAX_PIXELS: int

_Path = Union[str, PathLike[str]]

@final
class _Evaluator:
    def __new__(
        cls,
        num_classes: Optional[int] = None,
        class_names: Optional[Sequence[str]] = None,
        class_names_file: Optional[_Path] = None,
        preset: Optional[str] = None,
        background: Optional[int] = None,
        background_default: bool = True,
        ignore_index: Optional[int] = None,
        mean_classes: Optional[Sequence[Union[int, str]]] = None,
        label_map: Optional[Sequence[Tuple[int, int]]] = None,
        label_map_file: Optional[_Path] = None,
        label_map_on: str = "gt",
        label_map_strict: bool = False,
        reduce_zero_label: bool = False,
        metrics: Optional[Sequence[str]] = None,
        boundary_ratio: Optional[float] = None,
        boundary_px: Optional[int] = None,
        spacing: Optional[Sequence[float]] = None,
        bf_tolerance: Optional[float] = None,
        beta: float = 1.0,
        fwb_legacy_beta: bool = False,
        keep_per_image: bool = True,
    ) -> "_Evaluator": ...
    def update(
        self,
        pred: npt.ArrayLike,
        gt: npt.ArrayLike,
        key: Optional[str] = None,
        keys: Optional[Sequence[str]] = None,
        argmax: bool = False,
    ) -> bool: ...
    def compute(
        self,
        bootstrap: Optional[int] = None,
        seed: int = 0,
        level: float = 0.95,
        group_by: Optional[str] = None,
        average: str = "dataset",
        undefined_as: str = "skip",
    ) -> Dict[str, Any]: ...
    def confusion_matrix(self, normalize: Optional[str] = None) -> Union[npt.NDArray[np.int64], npt.NDArray[np.float64]]: ...
    def per_image_csv(self) -> str: ...
    def merge(self, other: "_Evaluator") -> None: ...
    def reset(self) -> None: ...
    def state(self) -> bytes: ...
    @staticmethod
    def from_state(data: bytes) -> "_Evaluator": ...
    @property
    def num_images(self) -> int: ...
    @property
    def class_names(self) -> List[str]: ...
    @property
    def keeps_per_image(self) -> bool: ...

@final
class _SodEvaluator:
    def __new__(cls, gt_threshold: int = 128, normalize: bool = True, wfm_skip_empty: bool = False) -> "_SodEvaluator": ...
    def step(self, pred: npt.ArrayLike, gt: npt.ArrayLike, normalize: Optional[bool] = None) -> None: ...
    def images(self) -> int: ...
    def summary_json(self) -> Optional[str]: ...
    def options_json(self) -> str: ...
    def merge(self, other: "_SodEvaluator") -> None: ...
    def state(self) -> bytes: ...
    @staticmethod
    def from_state(data: bytes) -> "_SodEvaluator": ...

def confusion(
    pred: npt.ArrayLike, gt: npt.ArrayLike, num_classes: int, ignore_index: Optional[int] = None
) -> npt.NDArray[np.int64]: ...
def weighted_fbeta(
    pred: npt.ArrayLike, gt: npt.ArrayLike, beta: float = 1.0, fwb_legacy_beta: bool = False
) -> Optional[float]: ...
def rescale_mask(mask: npt.ArrayLike, factor: str, pad_label: int = 0) -> npt.NDArray[np.uint16]: ...
def occupancy(
    mask: npt.ArrayLike,
    object_classes: Optional[Sequence[int]] = None,
    background: Optional[int] = ...,  # 0
    ignore_index: Optional[int] = None,
) -> Optional[float]: ...
def read_mask(path: _Path, max_pixels: int = ...) -> npt.NDArray[np.uint16]: ...
def score(
    pred_dir: _Path,
    gt_dir: _Path,
    num_classes: Optional[int] = None,
    class_names: Optional[Sequence[str]] = None,
    class_names_file: Optional[_Path] = None,
    preset: Optional[str] = None,
    background: Optional[int] = None,
    background_default: bool = True,
    ignore_index: Optional[int] = None,
    mean_classes: Optional[Sequence[str]] = None,
    label_map: Optional[Sequence[Tuple[int, int]]] = None,
    label_map_file: Optional[_Path] = None,
    label_map_on: str = "gt",
    label_map_strict: bool = False,
    reduce_zero_label: bool = False,
    pred_suffix: Optional[str] = None,
    gt_suffix: Optional[str] = None,
    allow_missing: bool = False,
    hidden: bool = False,
    metrics: Optional[Sequence[str]] = None,
    boundary_ratio: Optional[float] = None,
    boundary_px: Optional[int] = None,
    spacing: Optional[Sequence[float]] = None,
    bf_tolerance: Optional[float] = None,
    beta: float = 1.0,
    fwb_legacy_beta: bool = False,
    jobs: int = 0,
    bootstrap: Optional[int] = None,
    seed: int = 0,
    level: float = 0.95,
    max_pixels: int = ...,
    per_image_rows: bool = False,
    per_image: Optional[_Path] = None,
    per_image_legacy: Optional[_Path] = None,
    shard: Optional[str] = None,
    save_state: Optional[_Path] = None,
    group_by: Optional[str] = None,
    occupancy_bins: Optional[str] = None,
    object_classes: Optional[Sequence[int]] = None,
    bins_csv: Optional[_Path] = None,
    worst: Optional[int] = None,
    average: str = "dataset",
    undefined_as: str = "skip",
    confusion: Optional[_Path] = None,
    confusion_normalize: str = "none",
) -> Tuple[Dict[str, Any], Optional[str]]: ...
def _panic_for_tests() -> None: ...
