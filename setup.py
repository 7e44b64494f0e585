"""Builds hsgm's C++ extensions: the Recast/Detour navmesh binding, the renderer's pixel kernels
and its Embree ray tracer.

Package metadata lives in pyproject.toml; this file only declares the extensions.
Recast/Detour and Embree 3 come from the system (Debian/Ubuntu:
`apt-get install librecast-dev libembree-dev`; `make` does it); set RECAST_INCLUDE_DIR /
RECAST_LIB_DIR or EMBREE_INCLUDE_DIR / EMBREE_LIB_DIR to use other installations.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from pybind11.setup_helpers import Pybind11Extension, build_ext
from setuptools import setup

RECAST_INCLUDE_DIR = Path(os.environ.get("RECAST_INCLUDE_DIR", "/usr/include/recastnavigation"))
RECAST_LIB_DIR = os.environ.get("RECAST_LIB_DIR")

if not (RECAST_INCLUDE_DIR / "DetourNavMeshQuery.h").is_file():
    sys.exit(
        f"hsgm: Recast/Detour headers not found in {RECAST_INCLUDE_DIR}: "
        "run `sudo apt-get install librecast-dev` (`make` does it for you), "
        "or set RECAST_INCLUDE_DIR to where Recast.h lives."
    )

EMBREE_INCLUDE_DIR = Path(os.environ.get("EMBREE_INCLUDE_DIR", "/usr/include"))
EMBREE_LIB_DIR = os.environ.get("EMBREE_LIB_DIR")

if not (EMBREE_INCLUDE_DIR / "embree3" / "rtcore.h").is_file():
    sys.exit(
        f"hsgm: Embree 3 headers not found in {EMBREE_INCLUDE_DIR}/embree3: "
        "run `sudo apt-get install libembree-dev` (`make` does it for you), "
        "or set EMBREE_INCLUDE_DIR to the folder that holds embree3/rtcore.h."
    )

recast = Pybind11Extension(
    "hsgm.sim._recast",
    ["src/hsgm/sim/_recast.cpp"],
    include_dirs=[str(RECAST_INCLUDE_DIR)],
    library_dirs=[RECAST_LIB_DIR] if RECAST_LIB_DIR else [],
    libraries=["Recast", "Detour"],
    cxx_std=17,
    extra_compile_args=["-O2"],
)

raster = Pybind11Extension(
    "hsgm.sim._raster",
    ["src/hsgm/sim/_raster.cpp"],
    cxx_std=17,
    depends=["src/hsgm/sim/_shading.h"],
    extra_compile_args=["-O3"],
)

embree = Pybind11Extension(
    "hsgm.sim._embree",
    ["src/hsgm/sim/_embree.cpp"],
    include_dirs=[str(EMBREE_INCLUDE_DIR)],
    library_dirs=[EMBREE_LIB_DIR] if EMBREE_LIB_DIR else [],
    libraries=["embree3"],
    cxx_std=17,
    extra_compile_args=["-O3"],  # as _raster: no -march, so shading floats match the Open3D path bit for bit
    depends=["src/hsgm/sim/_shading.h"],
)

setup(ext_modules=[recast, raster, embree], cmdclass={"build_ext": build_ext})
