"""Builds hsgm's C++ extensions: the Recast/Detour navmesh binding and the renderer's pixel kernels.

Package metadata lives in pyproject.toml; this file only declares the extensions.
Recast/Detour comes from the system (Debian/Ubuntu: `apt-get install librecast-dev`);
set RECAST_INCLUDE_DIR / RECAST_LIB_DIR to use another installation.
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
    extra_compile_args=["-O3"],
)

setup(ext_modules=[recast, raster], cmdclass={"build_ext": build_ext})
