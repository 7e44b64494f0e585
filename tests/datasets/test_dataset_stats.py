"""`dataset_stats` on hand-built datasets and scenes: words, sentences, rooms, open plan, triangles."""

from __future__ import annotations

import numpy as np
import pytest

from hsgm.datasets.dataset import Dataset
from hsgm.datasets.stats import dataset_stats, open_plan_rooms, scene_stats, sentence_count
from hsgm.scenes.builder import SceneBuilder
from hsgm.scenes.model import Scene
from hsgm.scenes.samples import box_room, two_room_house
from hsgm.types import Episode, Goal, Instruction


def _episode(i: int, text: str, scene_id: str = "a/a.glb") -> Episode:
    start = np.zeros(3)
    return Episode(
        episode_id=str(i),
        scene_id=scene_id,
        start_position=start,
        start_yaw=0.0,
        instruction=Instruction(text),
        goals=(Goal(np.array([5.0, 0.0, 0.0]), 3.0),),
        geodesic_distance=5.0,
    )


def test_sentences_are_counted_by_their_ends() -> None:
    assert sentence_count("Walk out of the bedroom and turn left. Stop in front of the sink.") == 2
    assert sentence_count("Wait there") == 1
    assert sentence_count("Go up the stairs! Is that it? Stop...") == 3
    assert sentence_count("") == 0


def test_word_quantiles_and_sentences() -> None:
    texts = [" ".join(["go"] * n) + "." for n in range(1, 11)]  # 1..10 words, one sentence each
    texts[0] = "Go. Stop."  # 2 words, 2 sentences
    ds = Dataset("r2r", tuple(_episode(i, t) for i, t in enumerate(texts)))
    s = dataset_stats(ds)
    words = [2, *range(2, 11)]
    assert s["instruction_words_median"] == pytest.approx(float(np.median(words)))
    assert s["instruction_words_p90"] == pytest.approx(float(np.percentile(words, 90)))
    assert s["sentences_mean"] == pytest.approx(1.1)
    assert s["rooms_per_house"] is None and s["triangles_mean"] is None  # no scenes given


def _open_pair() -> Scene:
    """Two rooms joined by a 2.4 m opening (open plan) and a third behind a 0.9 m door."""
    b = SceneBuilder("open_pair")
    b.add_floor(0.0)
    a = b.add_room("kitchen", 0, [[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]])
    d = b.add_room("dining room", 0, [[4.0, 0.0], [8.0, 0.0], [8.0, 4.0], [4.0, 4.0]])
    c = b.add_room("bedroom", 0, [[8.0, 0.0], [11.0, 0.0], [11.0, 4.0], [8.0, 4.0]])
    floor = b.new_instance("floor", None)
    b.add_box(floor, (0.0, 0.0, -0.1), (11.0, 4.0, 0.0))
    b.add_doorway((4.0, 2.0), 2.4, 0, (a, d), "y")
    b.add_doorway((8.0, 2.0), 0.9, 0, (d, c), "y")
    return b.build()


def test_scene_statistics_by_construction() -> None:
    pair, house, room = _open_pair(), two_room_house(), box_room()
    assert open_plan_rooms(pair) == {0, 1}  # the bedroom's door is a door
    assert open_plan_rooms(house) == set()  # a 1.0 m doorway
    s = scene_stats([pair, house, room])
    assert s["rooms_per_house"] == pytest.approx((3 + 2 + 1) / 3)
    assert s["open_plan_fraction"] == pytest.approx(2 / 6)
    assert s["triangles_mean"] == pytest.approx((len(pair.faces) + len(house.faces) + len(room.faces)) / 3)
    assert len(pair.faces) == 12  # one box


def test_dataset_stats_use_the_scenes_of_its_episodes() -> None:
    ds = Dataset("r2r", (_episode(0, "Go.", "p/p.glb"), _episode(1, "Stop.", "h/h.glb")))
    scenes = {"p/p.glb": _open_pair(), "h/h.glb": two_room_house(), "unused/u.glb": box_room()}
    s = dataset_stats(ds, scenes)
    assert s["rooms_per_house"] == pytest.approx(2.5) and s["open_plan_fraction"] == pytest.approx(2 / 5)
