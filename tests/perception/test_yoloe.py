"""YOLO-E adapter end to end, offline: ultralytics' own architecture with random weights.

Needs the `yolo` extra (torch, torchvision, ultralytics, clip-anytorch): marked
`yolo`, deselected by default; run with `pytest -m yolo tests/perception`.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from hsgm.perception import CategoryMapper, YoloEConfig, YoloESegmenter, make_segmenter
from hsgm.perception.text_encoder import cache_path, tokenize
from hsgm.perception.yoloe import (
    embedding_dim,
    masks_from_result,
    random_yoloe,
    set_vocabulary,
)
from hsgm.scenes.categories import MPCAT40
from hsgm.scenes.samples import two_room_house
from hsgm.sim.renderer import Renderer
from hsgm.sim.rig import CameraRig
from hsgm.types import Observation, Pose, View

pytestmark = pytest.mark.yolo

PROMPTS = (("chair", "chair"), ("couch", "sofa"), ("tv", "tv_monitor"), ("potted plant", "plant"))


@pytest.fixture(scope="module")
def torch() -> Any:
    import torch

    torch.manual_seed(0)
    return torch


@pytest.fixture(scope="module")
def front_view() -> View:
    scene = two_room_house()
    return Renderer(scene, CameraRig.paper()).render(Pose([2.0, 1.5, 0.0], np.pi / 2))["front"]


@pytest.fixture(scope="module")
def random_segmenter(torch: Any) -> YoloESegmenter:
    """Random weights find nothing at the usual threshold; conf=1e-6 lets masks through."""
    torch.manual_seed(0)
    model = random_yoloe()
    features = np.random.default_rng(0).normal(size=(len(PROMPTS), embedding_dim(model)))
    set_vocabulary(model, [p for p, _ in PROMPTS], features.astype(np.float32))
    return YoloESegmenter(model, YoloEConfig(prompts=PROMPTS, conf=1e-6, min_pixels=1))


def test_random_model_segments_a_rendered_view(
    random_segmenter: YoloESegmenter, front_view: View
) -> None:
    masks = random_segmenter.segment(front_view)
    assert masks, "a random model at conf=1e-6 always proposes something"
    assert len(masks) <= random_segmenter.config.max_det
    for m in masks:
        assert m.mask.shape == (480, 640) and m.mask.dtype == np.bool_
        assert m.mask.any()
        assert m.category in {"chair", "sofa", "tv_monitor", "plant"}
        assert 1e-6 <= m.score <= 1.0 and m.view == "front" and m.source_id is None
    assert random_segmenter.model.model.names == {0: "chair", 1: "couch", 2: "tv", 3: "potted plant"}


def test_random_model_at_default_threshold_finds_nothing(
    random_segmenter: YoloESegmenter, front_view: View
) -> None:
    strict = YoloESegmenter(random_segmenter.model, YoloEConfig(prompts=PROMPTS, conf=0.9))
    assert strict.segment(front_view) == []


def hand_made_result(torch: Any, masks: Any, classes: list[int], scores: list[float]) -> Any:
    from ultralytics.engine.results import Results

    n = len(classes)
    boxes = torch.zeros((n, 6))
    boxes[:, 2:4] = 10.0  # boxes are not used by the adapter
    boxes[:, 4] = torch.tensor(scores)
    boxes[:, 5] = torch.tensor(classes, dtype=torch.float32)
    names = {0: "couch", 1: "tv", 2: "potted plant", 3: "spaceship", 4: "chest_of_drawers"}
    return Results(np.zeros((480, 640, 3), np.uint8), path="", names=names, boxes=boxes, masks=masks)


def test_hand_made_result_maps_categories_and_resizes_masks(torch: Any) -> None:
    """Half-resolution masks of known rectangles come back at 480 x 640, exactly doubled."""
    small = torch.zeros((5, 240, 320))
    small[0, 10:20, 30:50] = 1  # couch
    small[1, 100:140, 0:320] = 1  # tv
    small[2, 200:201, 300:301] = 1  # potted plant: one pixel -> 4 at full size
    small[3, 0:240, 0:320] = 1  # spaceship: no mpcat40 name, dropped
    small[4, 50:60, 50:60] = 1  # chest_of_drawers
    result = hand_made_result(torch, small, [0, 1, 2, 3, 4], [0.9, 0.8, 0.7, 0.6, 0.5])
    masks = masks_from_result(result, "left", (480, 640), CategoryMapper(), min_pixels=5)
    assert [(m.category, round(m.score, 3)) for m in masks] == [
        ("sofa", 0.9),
        ("tv_monitor", 0.8),
        ("chest_of_drawers", 0.5),
    ]
    expected = np.zeros((3, 480, 640), bool)
    expected[0, 20:40, 60:100] = True
    expected[1, 200:280, :] = True
    expected[2, 100:120, 100:120] = True
    for m, e in zip(masks, expected, strict=True):
        assert m.mask.dtype == np.bool_ and m.view == "left"
        assert np.array_equal(m.mask, e)
    kept_one_px = masks_from_result(result, "left", (480, 640), CategoryMapper(), min_pixels=4)
    assert [m.category for m in kept_one_px] == ["sofa", "tv_monitor", "plant", "chest_of_drawers"]
    assert int(kept_one_px[2].mask.sum()) == 4


def test_letterboxed_masks_lose_their_padding(torch: Any) -> None:
    """A 540 x 960 view runs at 384 x 640 (360 rows of content, 12 rows of padding each side)."""
    net = torch.zeros((2, 384, 640))
    net[0, 12:372, :] = 1  # exactly the content area
    net[1, 0:12, :] = 1  # only the top padding
    result = hand_made_result(torch, net, [0, 1], [0.5, 0.5])
    masks = masks_from_result(result, "front", (540, 960), CategoryMapper(), min_pixels=1)
    assert len(masks) == 1 and masks[0].mask.shape == (540, 960)
    assert masks[0].mask.all()


def test_empty_result_gives_no_masks(torch: Any) -> None:
    result = hand_made_result(torch, None, [], [])
    assert masks_from_result(result, "front", (480, 640), CategoryMapper()) == []


def save_fake_text_encoder(torch: Any, path: Path) -> None:
    """A tiny TorchScript stand-in for MobileCLIP: N x 77 tokens -> N x 512 unit features."""

    class Encoder(torch.nn.Module):
        def __init__(self) -> None:
            super().__init__()
            self.table = torch.nn.Embedding(97, 512)

        def forward(self, tokens: torch.Tensor) -> torch.Tensor:
            return torch.nn.functional.normalize(self.table(tokens % 97).mean(1), dim=-1)

    torch.jit.script(Encoder()).save(str(path))


@pytest.fixture(scope="module")
def user_files(torch: Any, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """What a user keeps locally: a YOLO-E .pt checkpoint and the text encoder file."""
    root = tmp_path_factory.mktemp("yoloe")
    weights, encoder = root / "yoloe-11s-seg.pt", root / "mobileclip_blt.ts"
    torch.manual_seed(0)
    random_yoloe().save(str(weights))
    save_fake_text_encoder(torch, encoder)
    return weights, encoder


def test_checkpoint_and_text_encoder_from_local_paths(
    torch: Any, tmp_path: Path, front_view: View, user_files: tuple[Path, Path]
) -> None:
    """The user path: a .pt checkpoint + a TorchScript encoder; embeddings cached per vocabulary."""
    weights, original = user_files
    encoder, cache = tmp_path / original.name, tmp_path / "cache"
    encoder.write_bytes(original.read_bytes())
    config = YoloEConfig(
        weights=weights, text_encoder=encoder, cache_dir=cache, prompts=PROMPTS, conf=1e-6, min_pixels=1
    )
    seg = make_segmenter("yoloe", **vars(config))
    assert isinstance(seg, YoloESegmenter)
    assert seg.model.model.names == {0: "chair", 1: "couch", 2: "tv", 3: "potted plant"}
    cached = cache_path(cache, [p for p, _ in PROMPTS], encoder.name)
    assert cached.is_file()
    # the class embeddings are the head's projection of the encoder's features
    ref = torch.jit.load(str(encoder))(torch.from_numpy(tokenize([p for p, _ in PROMPTS])))
    head = seg.model.model.model[-1]
    with torch.inference_mode():
        expected = head.get_tpe(ref[None].float())
    assert torch.allclose(seg.model.model.pe, expected, atol=1e-5)
    # with the vocabulary cached the encoder is no longer needed
    encoder.unlink()
    cached_only = YoloEConfig(weights=weights, text_encoder=None, cache_dir=cache, prompts=PROMPTS)
    again = YoloESegmenter.from_config(cached_only)
    assert torch.allclose(again.model.model.pe, expected, atol=1e-5)
    masks = seg.segment(front_view)
    assert masks and all(m.mask.shape == (480, 640) for m in masks)


def test_tokenizer_matches_clip_layout() -> None:
    tokens = tokenize(["chair", "chest of drawers", "x " * 200])
    assert tokens.shape == (3, 77) and tokens.dtype == np.int64
    assert tokens[0, :3].tolist() == [49406, 4269, 49407] and not tokens[0, 3:].any()
    assert tokens[1, 0] == 49406 and tokens[1, 4] == 49407 and not tokens[1, 5:].any()
    assert tokens[2, 0] == 49406 and tokens[2, 76] == 49407  # truncated, still closed


NETWORK_GUARD = textwrap.dedent(
    """
    import socket, sys
    attempts = []
    def refuse(*args, **kwargs):
        attempts.append(args[:2])
        raise OSError("network blocked by the test")
    socket.getaddrinfo = refuse
    socket.socket.connect = lambda self, addr: refuse(addr)
    import numpy as np
    from hsgm.perception import make_segmenter
    from hsgm.types import CameraSpec, View
    weights, encoder, cache = sys.argv[1:4]
    seg = make_segmenter(
        "yoloe", weights=weights, text_encoder=encoder, cache_dir=cache,
        prompts=(("chair", "chair"), ("couch", "sofa")), conf=1e-6, min_pixels=1,
    )
    rgb = np.random.default_rng(0).integers(0, 255, (480, 640, 3), dtype=np.uint8)
    masks = seg.segment(View(CameraSpec(), rgb, np.ones((480, 640), np.float32), np.eye(4)))
    print("masks", len(masks), "attempts", attempts)
    """
)


def test_nothing_reaches_for_the_network(user_files: tuple[Path, Path], tmp_path: Path) -> None:
    """A fresh process with sockets refused: import, load weights, embed prompts, predict."""
    weights, encoder = user_files
    out = subprocess.run(
        [sys.executable, "-c", NETWORK_GUARD, str(weights), str(encoder), str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    last = out.stdout.strip().splitlines()[-1]
    assert last.endswith("attempts []"), last
    assert int(last.split()[1]) > 0


def test_categories_of_default_prompts_are_mpcat40() -> None:
    assert all(c in MPCAT40 for _, c in YoloEConfig().prompts)


def test_yoloe_masks_flow_into_the_semantic_map(
    torch: Any, random_segmenter: YoloESegmenter
) -> None:
    """A hand-made 'couch' result on the sofa's pixels becomes a sofa instance in its true box;
    the random model's masks of a whole observation become instances too."""
    from hsgm.mapping.semantic import SemanticMap

    scene = two_room_house()
    pose = Pose([2.0, 1.5, 0.0], np.pi / 2)
    views = Renderer(scene, CameraRig.paper()).render(pose)
    (sofa,) = scene.instances_of("sofa")
    half = torch.from_numpy(views["front"].instance[::2, ::2] == sofa.id).float()[None]
    result = hand_made_result(torch, half, [0], [0.8])  # class 0 is "couch"
    masks = masks_from_result(result, "front", (480, 640), CategoryMapper())
    assert [m.category for m in masks] == ["sofa"]
    semantic = SemanticMap()
    assert semantic.update(Observation(views, pose), masks) == [0]
    (inst,) = semantic.snapshot().instances
    lo, hi = scene.instance_bounds()[sofa.id]
    assert inst.label == "sofa" and np.all(inst.center >= lo - 0.05) and np.all(inst.center <= hi + 0.05)

    predicted = [m for v in views.values() for m in random_segmenter.segment(v)]
    ids = SemanticMap().update(Observation(views, pose), predicted)
    assert len(ids) == len(predicted) and max(ids) >= 0


def test_masks_come_back_at_the_views_own_resolution(random_segmenter: YoloESegmenter) -> None:
    """The authors' 540 x 960 camera: the network runs letterboxed, masks come back 540 x 960."""
    rig = CameraRig.paper(width=960, height=540, pitch_deg=-30.0)
    view = Renderer(two_room_house(), rig).render(Pose([2.0, 1.5, 0.0], np.pi / 2))["front"]
    masks = random_segmenter.segment(view)
    assert masks and all(m.mask.shape == (540, 960) and m.mask.dtype == np.bool_ for m in masks)
