"""hsgm.perception: segmenters that find object instances in camera views.

`GroundTruthSegmenter` reads the simulator's instance image; `YoloESegmenter`
runs ultralytics' YOLO-E (optional `yolo` extra, imported lazily).
"""

from hsgm.perception.base import Segmenter
from hsgm.perception.factory import SEGMENTERS, make_segmenter
from hsgm.perception.ground_truth import GroundTruthSegmenter
from hsgm.perception.vocabulary import DEFAULT_PROMPTS, CategoryMapper
from hsgm.perception.yoloe import YoloEConfig, YoloESegmenter

__all__ = [
    "DEFAULT_PROMPTS",
    "SEGMENTERS",
    "CategoryMapper",
    "GroundTruthSegmenter",
    "Segmenter",
    "YoloEConfig",
    "YoloESegmenter",
    "make_segmenter",
]
