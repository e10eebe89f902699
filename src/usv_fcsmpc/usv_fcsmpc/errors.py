"""
Exceptions of usv_fcsmpc.
"""


class FcsMpcError(Exception):
    """Base class of every usv_fcsmpc error."""


class ConfigError(FcsMpcError, ValueError):
    """A CAS parameter is unknown, not a number, non-finite or outside its range (names key and source)."""


class ObstacleError(FcsMpcError, ValueError):
    """An obstacle is malformed: non-finite coordinates, radius <= 0, fewer than 3 polygon vertices."""


class InputError(FcsMpcError, ValueError):
    """An input of :meth:`usv_fcsmpc.controller.FcsMpc.step` is malformed (names which and why)."""
