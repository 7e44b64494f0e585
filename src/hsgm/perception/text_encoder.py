"""YOLO-E class embeddings from MobileCLIP text features, cached per vocabulary on disk.

YOLO-E's text prompts are MobileCLIP text features (one 512-d unit vector per
prompt) that the detector's own head then projects. The encoder is a TorchScript
file (`mobileclip_blt.ts`) the user keeps locally: it is never downloaded. The
features depend only on the encoder and the prompts, so they are cached under
`cache_dir` keyed by both; with a cached vocabulary the encoder is not needed.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.util
import os
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from hsgm.errors import MissingDependencyError, PerceptionError, require

ENCODER_NAME = "mobileclip_blt.ts"  # the text encoder YOLO-E (v8, 11) was trained with
CONTEXT_LENGTH = 77  # CLIP's token context


def cache_path(cache_dir: Path, prompts: Sequence[str], encoder_name: str = ENCODER_NAME) -> Path:
    """Where the text features of `prompts` under encoder `encoder_name` are cached."""
    key = hashlib.sha256("\n".join([encoder_name, *prompts]).encode()).hexdigest()[:16]
    return Path(cache_dir) / f"{Path(encoder_name).stem}-{len(prompts)}-{key}.npz"


def text_features(
    prompts: Sequence[str], encoder: Path | None, cache_dir: Path
) -> npt.NDArray[np.float32]:
    """MobileCLIP features of `prompts` (N x D float32), from the cache or from `encoder`."""
    if not prompts:
        raise PerceptionError("YOLO-E vocabulary is empty: give at least one text prompt")
    name = Path(encoder).name if encoder is not None else ENCODER_NAME
    cached = cache_path(cache_dir, prompts, name)
    size = Path(encoder).stat().st_size if encoder is not None and Path(encoder).is_file() else None
    features = _read_cache(cached, prompts, size)
    if features is not None:
        return features
    if encoder is None or size is None:
        raise PerceptionError(_missing_encoder_message(encoder, cached))
    features = encode_prompts(Path(encoder), prompts)
    _write_cache(cached, prompts, features, size)
    return features


def encode_prompts(encoder: Path, prompts: Sequence[str]) -> npt.NDArray[np.float32]:
    """Run the TorchScript text encoder at `encoder` on `prompts` (N x D, unit rows)."""
    torch: Any = require("torch", "yolo", "YOLO-E text prompts")
    try:
        with warnings.catch_warnings():  # torch 2.14 marks TorchScript deprecated; it still loads
            warnings.simplefilter("ignore", FutureWarning)
            model = torch.jit.load(str(encoder), map_location="cpu")
    except (RuntimeError, ValueError) as exc:
        raise PerceptionError(
            f"cannot load the MobileCLIP text encoder '{encoder}': {exc}; it must be the "
            f"TorchScript file {ENCODER_NAME} that ultralytics' YOLO-E uses"
        ) from exc
    model.eval()
    with torch.inference_mode():
        out = model(torch.from_numpy(tokenize(prompts)))
    features = np.asarray(out.float().cpu().numpy(), dtype=np.float32)
    if features.ndim != 2 or features.shape[0] != len(prompts):
        raise PerceptionError(
            f"text encoder '{encoder}' returned features of shape {features.shape}, "
            f"expected ({len(prompts)}, D)"
        )
    return features / np.maximum(np.linalg.norm(features, axis=1, keepdims=True), 1e-12)


def tokenize(prompts: Sequence[str]) -> npt.NDArray[np.int64]:
    """CLIP BPE tokens, N x 77 int64: start token, text, end token, zero padding."""
    tok = _clip_tokenizer()
    sot, eot = tok.encoder["<|startoftext|>"], tok.encoder["<|endoftext|>"]
    out = np.zeros((len(prompts), CONTEXT_LENGTH), dtype=np.int64)
    for row, text in enumerate(prompts):  # one row per prompt, not per pixel
        ids = [*[sot, *tok.encode(text)][: CONTEXT_LENGTH - 1], eot]
        out[row, : len(ids)] = ids
    return out


@functools.lru_cache(maxsize=1)
def _clip_tokenizer() -> Any:
    """CLIP's SimpleTokenizer from the `clip` package, loaded without its package __init__.

    `clip/__init__.py` imports `pkg_resources`, which recent setuptools no longer
    ship; the tokenizer module itself needs only ftfy and regex. Loaded once per process.
    """
    missing = MissingDependencyError("clip-anytorch", "yolo", "YOLO-E text prompts (CLIP BPE)")
    spec = importlib.util.find_spec("clip")
    locations = list(spec.submodule_search_locations or []) if spec else []
    path = Path(locations[0]) / "simple_tokenizer.py" if locations else None
    if path is None or not path.is_file():
        raise missing
    mod_spec = importlib.util.spec_from_file_location("_hsgm_clip_tokenizer", path)
    if mod_spec is None or mod_spec.loader is None:
        raise missing
    module = importlib.util.module_from_spec(mod_spec)
    mod_spec.loader.exec_module(module)
    return module.SimpleTokenizer()


def _read_cache(
    path: Path, prompts: Sequence[str], encoder_size: int | None
) -> npt.NDArray[np.float32] | None:
    """Cached features if `path` holds these prompts (and, when known, this encoder's size)."""
    if not path.is_file():
        return None
    try:
        with np.load(path, allow_pickle=False) as data:
            names, features, size = data["prompts"], data["features"], int(data["encoder_size"])
    except (OSError, ValueError, KeyError):
        return None  # a corrupt or foreign file: recompute and overwrite it
    if names.tolist() != list(prompts) or features.shape[0] != len(prompts):
        return None
    if encoder_size is not None and size != encoder_size:
        return None  # another encoder with the same file name
    return np.asarray(features, dtype=np.float32)


def _write_cache(
    path: Path, prompts: Sequence[str], features: npt.NDArray[np.float32], encoder_size: int
) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.npz")
    np.savez(
        tmp,
        prompts=np.asarray(list(prompts), dtype=np.str_),
        features=features,
        encoder_size=np.int64(encoder_size),
    )
    os.replace(tmp, path)


def _missing_encoder_message(encoder: Path | None, cached: Path) -> str:
    where = f"was not found at '{encoder}'" if encoder is not None else "was not given"
    return (
        f"YOLO-E text prompts need the MobileCLIP text encoder ({ENCODER_NAME}), which {where}, "
        f"and no cached embeddings for this vocabulary exist at '{cached}'. Copy the encoder "
        "(from the ultralytics assets release) to a local path and pass it as "
        "`text_encoder` / `--text-encoder`; hsgm never downloads it"
    )
