"""YOLO-E open-vocabulary instance segmentation (ultralytics), strictly offline.

The checkpoint and the MobileCLIP text encoder come from local paths the user
gives; nothing is ever downloaded. `offline_ultralytics()` shuts ultralytics'
network paths (its online probe, pip auto-install, usage events) before use.
torch and ultralytics are imported lazily: install them with the `yolo` extra.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from hsgm.errors import ConfigError, PerceptionError, require
from hsgm.paths import data_dir
from hsgm.perception.text_encoder import text_features
from hsgm.perception.vocabulary import DEFAULT_PROMPTS, CategoryMapper
from hsgm.scenes.categories import MPCAT40
from hsgm.types import InstanceMask, View

# Read by ultralytics when it is first imported: no online probe, no pip auto-install.
OFFLINE_ENV: dict[str, str] = {"YOLO_OFFLINE": "1", "YOLO_AUTOINSTALL": "false"}
RANDOM_MODEL_CONFIG = "yoloe-11s-seg.yaml"  # ultralytics' own architecture file (random weights)


@dataclass(frozen=True)
class YoloEConfig:
    """YOLO-E segmenter settings. Paths are local files; nothing is downloaded."""

    weights: Path | None = None
    """YOLO-E segmentation checkpoint (.pt), e.g. yoloe-11s-seg.pt or yoloe-11s-seg-pf.pt."""
    text_encoder: Path | None = None
    """MobileCLIP TorchScript text encoder (mobileclip_blt.ts); unneeded once cached."""
    cache_dir: Path | None = None
    """Where text features are cached per vocabulary; None: `data_dir()/yoloe`."""
    prompts: tuple[tuple[str, str], ...] = DEFAULT_PROMPTS
    """(text prompt, mpcat40 category) pairs: the open vocabulary."""
    conf: float = 0.25
    """Minimum detection confidence (ultralytics' default)."""
    iou: float = 0.7
    """Non-maximum-suppression IoU threshold (ultralytics' default)."""
    imgsz: int = 640
    """Network input size (px, longest side, multiple of 32)."""
    max_det: int = 100
    """Most detections kept per image."""
    min_pixels: int = 50
    """Masks with fewer pixels (at the view's resolution) are dropped."""
    device: str = "cpu"
    """torch device, e.g. "cpu" or "cuda:0"."""
    unknown_category: str | None = None
    """Category for class names with no mpcat40 mapping; None drops them."""

    def __post_init__(self) -> None:
        if not 0.0 < self.conf <= 1.0 or not 0.0 < self.iou <= 1.0:
            raise ConfigError(f"YoloEConfig: conf, iou must be in (0, 1]: {self.conf}, {self.iou}")
        if self.imgsz <= 0 or self.imgsz % 32:
            raise ConfigError(f"YoloEConfig.imgsz must be a positive multiple of 32: {self.imgsz}")
        if not self.prompts:
            raise ConfigError("YoloEConfig.prompts is empty: give at least one (prompt, category)")
        bad = sorted({c for _, c in self.prompts if c not in MPCAT40})
        if bad:
            raise ConfigError(f"YoloEConfig.prompts map to non-mpcat40 categories {bad[:5]}")

    @property
    def prompt_texts(self) -> list[str]:
        return [p for p, _ in self.prompts]

    def resolved_cache_dir(self) -> Path:
        return Path(self.cache_dir) if self.cache_dir is not None else data_dir() / "yoloe"


class YoloESegmenter:
    """Runs a YOLO-E model on a view's RGB image and returns mpcat40 instance masks.

    `model` is an ultralytics `YOLOE` whose classes are already set (see
    `from_config`, or `set_vocabulary` for embeddings you computed yourself).
    """

    def __init__(
        self,
        model: Any,
        config: YoloEConfig | None = None,
        category_of: Callable[[str], str | None] | None = None,
    ) -> None:
        self.config = config if config is not None else YoloEConfig()
        self._model = model
        self._category_of = category_of or CategoryMapper(
            self.config.prompts, unknown=self.config.unknown_category
        )

    @classmethod
    def from_config(cls, config: YoloEConfig) -> YoloESegmenter:
        """Load the checkpoint and set the prompt vocabulary (prompt-free models keep theirs)."""
        model = load_yoloe(config.weights)
        if not is_prompt_free(model):
            features = text_features(
                config.prompt_texts, config.text_encoder, config.resolved_cache_dir()
            )
            set_vocabulary(model, config.prompt_texts, features)
        return cls(model, config)

    @property
    def model(self) -> Any:
        return self._model

    def segment(self, view: View) -> list[InstanceMask]:
        """Instances in `view.rgb`; masks are H x W bool at the view's resolution."""
        rgb = _checked_rgb(view)
        c = self.config
        results = self._model.predict(
            np.ascontiguousarray(rgb[..., ::-1]),  # ultralytics reads numpy images as BGR
            conf=c.conf,
            iou=c.iou,
            imgsz=c.imgsz,
            max_det=c.max_det,
            device=c.device,
            retina_masks=False,
            verbose=False,
        )
        return masks_from_result(
            results[0], view.camera.name, rgb.shape[:2], self._category_of, c.min_pixels
        )


def masks_from_result(
    result: Any,
    view_name: str,
    shape: tuple[int, int],
    category_of: Callable[[str], str | None],
    min_pixels: int = 1,
) -> list[InstanceMask]:
    """Convert one ultralytics `Results` into InstanceMasks at `shape` (H, W).

    Masks in the network's letterboxed input space are un-padded and resized to
    `shape`; class ids are named by `result.names` and mapped by `category_of`
    (None drops the detection); masks under `min_pixels` pixels are dropped.
    """
    if result.masks is None or result.boxes is None or len(result.boxes) == 0:
        return []
    masks = _masks_at(result.masks.data, shape)
    classes = result.boxes.cls.detach().cpu().numpy().astype(np.int64)
    scores = result.boxes.conf.detach().cpu().numpy().astype(np.float64)
    if not len(classes) == len(scores) == len(masks):
        raise PerceptionError(
            f"YOLO-E result for view '{view_name}' has {len(masks)} masks but "
            f"{len(classes)} boxes: cannot pair them"
        )
    categories = [category_of(_class_name(result.names, k)) for k in classes.tolist()]
    big = masks.reshape(len(masks), -1).sum(axis=1) >= min_pixels
    return [
        InstanceMask(cat, masks[j], score=float(scores[j]), view=view_name)
        for j, cat in enumerate(categories)
        if cat is not None and big[j]
    ]


def offline_ultralytics() -> Any:
    """Import ultralytics with its network paths shut, and return the module.

    Sets YOLO_OFFLINE / YOLO_AUTOINSTALL in this process's environment (read at
    ultralytics' first import: no DNS probe, no pip auto-install) and, for an
    ultralytics imported earlier, clears its online / auto-install flags and
    disables its usage events in place.
    """
    os.environ.update(OFFLINE_ENV)
    ultralytics: Any = require("ultralytics", "yolo", "The YOLO-E segmenter")
    for name in ("ultralytics.utils", "ultralytics.utils.checks"):
        module = sys.modules.get(name)
        for flag in ("ONLINE", "AUTOINSTALL"):
            if module is not None and hasattr(module, flag):
                setattr(module, flag, False)
    events = getattr(sys.modules.get("ultralytics.utils.events"), "events", None)
    if events is not None:
        events.enabled = False
    return ultralytics


def load_yoloe(weights: Path | str | None) -> Any:
    """An ultralytics YOLOE segmentation model from a local checkpoint file."""
    if weights is None:
        raise PerceptionError(
            "the YOLO-E segmenter needs a checkpoint: pass `weights` (--yoloe-weights) with the "
            "local path of a YOLO-E segmentation checkpoint such as yoloe-11s-seg.pt"
        )
    path = Path(weights).expanduser()
    if not path.is_file():
        raise PerceptionError(
            f"YOLO-E weights not found at '{path}': copy a YOLO-E segmentation checkpoint "
            "(e.g. yoloe-11s-seg.pt) there or pass the path where it is (hsgm never downloads it)"
        )
    if path.suffix != ".pt":
        raise PerceptionError(f"YOLO-E weights '{path}' must be an ultralytics .pt checkpoint")
    ultralytics = offline_ultralytics()
    try:
        model = ultralytics.YOLOE(str(path))
    except Exception as exc:  # ultralytics raises many kinds on a bad file
        raise PerceptionError(f"cannot load YOLO-E weights '{path}': {exc}") from exc
    if model.task != "segment":
        raise PerceptionError(
            f"'{path}' is a YOLO-E '{model.task}' checkpoint; use a segmentation one (*-seg.pt)"
        )
    return model


def random_yoloe(config: str = RANDOM_MODEL_CONFIG) -> Any:
    """A YOLO-E built from ultralytics' own model configuration with random weights.

    For tests and benchmarks: finds nothing real, but runs the whole pipeline.
    """
    return offline_ultralytics().YOLOE(config)


def is_prompt_free(model: Any) -> bool:
    """True for YOLO-E's prompt-free checkpoints (*-pf.pt): their vocabulary is built in."""
    return hasattr(model.model.model[-1], "lrpc")


def embedding_dim(model: Any) -> int:
    """Width of the text features the model's head takes (512 for MobileCLIP)."""
    return int(model.model.model[-1].embed)


def set_vocabulary(model: Any, prompts: Sequence[str], features: npt.NDArray[np.float32]) -> None:
    """Set the model's classes to `prompts` from their text features (N x D, MobileCLIP)."""
    torch: Any = require("torch", "yolo", "The YOLO-E segmenter")
    if features.shape != (len(prompts), embedding_dim(model)):
        raise PerceptionError(
            f"YOLO-E text features have shape {features.shape}, expected "
            f"({len(prompts)}, {embedding_dim(model)}): the text encoder does not match the model"
        )
    param = next(model.model.parameters())
    feats = torch.from_numpy(np.ascontiguousarray(features))[None].to(param.device, param.dtype)
    with torch.inference_mode():
        embeddings = model.model.model[-1].get_tpe(feats)
    model.set_classes(list(prompts), embeddings.clone())


def _class_name(names: Any, k: int) -> str:
    try:
        return str(names[k])
    except (KeyError, IndexError) as exc:
        raise PerceptionError(f"YOLO-E returned class id {k}, which its names table lacks") from exc


def _masks_at(data: Any, shape: tuple[int, int]) -> npt.NDArray[np.bool_]:
    """N x h x W mask tensor (letterboxed network space) -> N x H x W bool at `shape`."""
    masks = data.float()
    if tuple(masks.shape[1:]) != tuple(shape):
        ops: Any = require("ultralytics.utils.ops", "yolo", "The YOLO-E segmenter")
        masks = ops.scale_masks(masks[None], shape)[0]
    return np.asarray(masks.detach().cpu().numpy() > 0.5)


def _checked_rgb(view: View) -> npt.NDArray[np.uint8]:
    rgb = view.rgb
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
        raise PerceptionError(
            f"YOLO-E needs an H x W x 3 uint8 RGB image; view '{view.camera.name}' has "
            f"{rgb.shape} {rgb.dtype}"
        )
    return rgb
