"""
Rewrite the wheel builder's paths baked into the ROS 2 wheels' exported CMake files.

The ros-jazzy-* wheels were built under ``/opt/python/cp311-cp311``; their exported ``*.cmake`` files
name that interpreter's include directory and its numpy include directory. ``colcon build`` of an
interface package fails on those paths, so they are replaced by the local interpreter's and numpy's.
Idempotent: a second run finds nothing to replace.

Usage: ``python fix_wheel_cmake_paths.py VENV``
"""
import sys
import sysconfig
from pathlib import Path

import numpy

BUILDER_PREFIX = "/opt/python/cp311-cp311"
BUILDER_PY_INCLUDE = BUILDER_PREFIX + "/include/python3.11"
BUILDER_NUMPY_INCLUDE = BUILDER_PREFIX + "/lib/python3.11/site-packages/numpy/_core/include"


def main(venv: Path) -> int:
    """Rewrite every exported CMake file under ``venv``; return the number of files changed."""
    replacements = {
        BUILDER_NUMPY_INCLUDE: numpy.get_include(),
        BUILDER_PY_INCLUDE: sysconfig.get_paths()["include"],
    }
    changed = 0
    for path in venv.rglob("*.cmake"):
        text = path.read_text(errors="surrogateescape")
        if BUILDER_PREFIX not in text:
            continue
        new = text
        for old, local in replacements.items():
            new = new.replace(old, local)
        if new != text:
            path.write_text(new, errors="surrogateescape")
            changed += 1
    return changed


if __name__ == "__main__":
    n = main(Path(sys.argv[1]))
    print(f"[setup] rewrote builder paths in {n} CMake files", file=sys.stderr)
