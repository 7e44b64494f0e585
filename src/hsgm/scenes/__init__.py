"""Scenes: the Scene model, file I/O, built-in samples and procedural houses."""

from hsgm.scenes.builder import SceneBuilder, box_mesh
from hsgm.scenes.io import load_scene, save_scene
from hsgm.scenes.model import Doorway, Floor, Instance, Room, Scene

__all__ = ["Doorway", "Floor", "Instance", "Room", "Scene", "SceneBuilder", "box_mesh", "load_scene", "save_scene"]
