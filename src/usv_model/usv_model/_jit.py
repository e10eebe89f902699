"""
Numba's ``njit`` when numba is importable, else a no-op decorator (same results, slower).
"""
from __future__ import annotations

from collections.abc import Callable
from typing import Any

try:  # pragma: no cover - exercised by whichever interpreter runs the tests
    from numba import njit as _numba_njit

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover
    HAVE_NUMBA = False


def njit(*args: Any, **kwargs: Any) -> Callable:
    """Compile with ``numba.njit(cache=True, ...)`` or return the function unchanged."""
    kwargs.setdefault("cache", True)
    if HAVE_NUMBA:
        return _numba_njit(*args, **kwargs)
    if args and callable(args[0]):
        return args[0]
    return lambda f: f
