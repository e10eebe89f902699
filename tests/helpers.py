"""
Helpers shared by the cross-package tests (importable as ``helpers``; tests/ is on pytest's pythonpath).
"""
from __future__ import annotations

from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def in_private_network() -> bool:
    """True when the only network interface is the loopback one."""
    try:  # per network namespace, unlike /sys/class/net, which shows the mount's namespace
        lines = Path("/proc/self/net/dev").read_text().splitlines()[2:]
    except OSError:
        return False
    return {line.split(":", 1)[0].strip() for line in lines} == {"lo"}
