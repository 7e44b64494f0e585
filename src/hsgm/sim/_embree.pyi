"""Type stub of the Embree binding (src/hsgm/sim/_embree.cpp). Arrays are C-contiguous, dtypes exact."""

import numpy as np
import numpy.typing as npt

EMBREE_VERSION: str

class Bvh:
    """An Embree 3 BVH over triangles (robust intersection); immutable, safe to trace from many threads."""

    def __init__(self, vertices: npt.NDArray[np.float32], faces: npt.NDArray[np.uint32], quality: str = "medium") -> None: ...
    @property
    def build_ms(self) -> float: ...
    @property
    def n_faces(self) -> int: ...
    def intersect(self, rays: npt.NDArray[np.float32], t_out: npt.NDArray[np.float32],
                  face_out: npt.NDArray[np.uint32], n_threads: int, coherent: bool = True) -> None: ...
    def render(self, base: npt.NDArray[np.float32], starts: npt.NDArray[np.int64], widths: npt.NDArray[np.int32],
               origins: npt.NDArray[np.float32], yaw: float, max_depth: npt.NDArray[np.float32],
               face_rgba: npt.NDArray[np.uint32], face_texture: npt.NDArray[np.uint8],
               face_instance: npt.NDArray[np.int32], sky: int, rgb_out: npt.NDArray[np.uint8],
               depth_out: npt.NDArray[np.float32], instance_out: npt.NDArray[np.int32], n_threads: int) -> float:
        """Traces and shades all cameras; returns the CPU seconds its threads spent."""
