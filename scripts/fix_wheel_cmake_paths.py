"""
Point the ROS 2 wheels' exported CMake files at this machine's Python and numpy include directories.

The ros-jazzy-* wheels were built under ``/opt/python/cp311-cp311``; their exported ``*.cmake`` files
name that interpreter's include directory and its numpy include directory, and ``colcon build`` of an
interface package fails on them. Every absolute ``.../include/python3.X`` and
``.../site-packages/numpy/_core/include`` entry is replaced by the local interpreter's and numpy's,
whatever path it names (the builder's, or a stale one from another venv), so a second run changes
nothing. Files are replaced, not written in place: an installer may have hard-linked them to its
cache, which must keep the wheel's own bytes.

Usage: ``python fix_wheel_cmake_paths.py VENV``
"""
import os
import re
import sys
import sysconfig
import tempfile
from pathlib import Path

import numpy

PY_INCLUDE = re.compile(r'[^";\s]*/include/python3\.\d+(?=[";\s])')
NUMPY_INCLUDE = re.compile(r'[^";\s]*/site-packages/numpy/_core/include(?=[";\s])')


def rewrite(text: str, py_include: str, numpy_include: str) -> str:
    """The CMake text with both include entries pointing at the local directories."""
    text = NUMPY_INCLUDE.sub(lambda _m: numpy_include, text)
    return PY_INCLUDE.sub(lambda _m: py_include, text)


def main(venv: Path) -> int:
    """Rewrite every exported CMake file under ``venv``; return the number of files changed."""
    py_include = sysconfig.get_paths()["include"]
    numpy_include = numpy.get_include()
    changed = 0
    for path in venv.rglob("*.cmake"):
        text = path.read_text(errors="surrogateescape")
        if "numpy/_core/include" not in text and "/include/python3" not in text:
            continue
        new = rewrite(text, py_include, numpy_include)
        if new == text:
            continue
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
        with os.fdopen(fd, "w", errors="surrogateescape") as f:
            f.write(new)
        os.chmod(tmp, path.stat().st_mode & 0o777)
        os.replace(tmp, path)
        changed += 1
    return changed


if __name__ == "__main__":
    n = main(Path(sys.argv[1]))
    print(f"[setup] pointed {n} CMake files at this machine's Python and numpy include directories",
          file=sys.stderr)
