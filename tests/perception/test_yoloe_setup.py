"""YOLO-E setup that needs no torch: vocabulary mapping, config checks, clear errors, the cache."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from hsgm.errors import ConfigError, HsgmError, PerceptionError
from hsgm.perception import DEFAULT_PROMPTS, CategoryMapper, YoloEConfig, make_segmenter
from hsgm.perception.text_encoder import _write_cache, cache_path, text_features
from hsgm.perception.vocabulary import normalize_name
from hsgm.perception.yoloe import load_yoloe
from hsgm.scenes.categories import MPCAT40, STRUCTURE


def test_detector_names_map_to_mpcat40() -> None:
    mapper = CategoryMapper()
    assert mapper("couch") == "sofa"
    assert mapper("TV") == "tv_monitor"
    assert mapper("potted plant") == "plant"
    assert mapper("Chest_of_Drawers") == "chest_of_drawers"  # an mpcat40 name, any spelling
    assert mapper("refrigerator") == "appliances"
    assert mapper("spaceship") is None
    assert mapper("wall") is None  # structure is not an object category
    assert CategoryMapper(unknown="misc")("spaceship") == "misc"
    assert normalize_name("  Dining_Table-top ") == "dining table top"


def test_default_vocabulary_is_objects_only_and_complete() -> None:
    categories = {c for _, c in DEFAULT_PROMPTS}
    assert categories <= set(MPCAT40) and not categories & STRUCTURE
    prompts = [p for p, _ in DEFAULT_PROMPTS]
    assert len(prompts) == len(set(prompts))
    mapper = CategoryMapper()
    assert all(mapper(p) == c for p, c in DEFAULT_PROMPTS)


def test_config_rejects_bad_values() -> None:
    with pytest.raises(ConfigError, match="imgsz"):
        YoloEConfig(imgsz=500)
    with pytest.raises(ConfigError, match="conf"):
        YoloEConfig(conf=0.0)
    with pytest.raises(ConfigError, match="non-mpcat40"):
        YoloEConfig(prompts=(("couch", "couch"),))
    with pytest.raises(ConfigError, match="empty"):
        YoloEConfig(prompts=())


def test_missing_weights_say_where_and_what_to_do(tmp_path: Path) -> None:
    with pytest.raises(PerceptionError, match="needs a checkpoint"):
        load_yoloe(None)
    missing = tmp_path / "yoloe-11s-seg.pt"
    with pytest.raises(PerceptionError, match=f"not found at '{re.escape(str(missing))}'.*never downloads"):
        make_segmenter("yoloe", weights=missing)
    not_pt = tmp_path / "model.onnx"
    not_pt.write_bytes(b"x")
    with pytest.raises(PerceptionError, match=r"\.pt checkpoint"):
        load_yoloe(not_pt)


def test_missing_text_encoder_names_the_path_and_the_cache(tmp_path: Path) -> None:
    encoder = tmp_path / "mobileclip_blt.ts"
    with pytest.raises(PerceptionError, match=f"was not found at '{re.escape(str(encoder))}'.*never downloads"):
        text_features(["chair"], encoder, tmp_path / "cache")
    with pytest.raises(PerceptionError, match="was not given"):
        text_features(["chair"], None, tmp_path / "cache")


def test_cached_vocabulary_needs_no_encoder_and_no_torch(tmp_path: Path) -> None:
    prompts = ["chair", "couch"]
    features = np.eye(2, 512, dtype=np.float32)
    path = cache_path(tmp_path, prompts)
    _write_cache(path, prompts, features, encoder_size=123)
    assert np.array_equal(text_features(prompts, None, tmp_path), features)
    # another vocabulary or another encoder file is a different cache entry
    assert cache_path(tmp_path, ["chair"]) != path
    assert cache_path(tmp_path, prompts, "mobileclip2_b.ts") != path
    # an encoder of another size under the same name invalidates the entry
    other = tmp_path / "mobileclip_blt.ts"
    other.write_bytes(b"not torchscript")
    # -> recomputed: a clear error either way (no torch installed, or not a TorchScript file)
    with pytest.raises(HsgmError, match=r"'torch'|cannot load the MobileCLIP text encoder"):
        text_features(prompts, other, tmp_path)
