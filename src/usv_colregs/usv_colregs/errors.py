"""
Exceptions of usv_colregs.
"""


class ColregsError(Exception):
    """Base class of every usv_colregs error."""


class ColregsInputError(ColregsError, ValueError):
    """A vessel state, configuration value or input record is non-finite or out of range (names which)."""


class TrajectoryError(ColregsError, ValueError):
    """A trajectory file or run directory cannot be evaluated (names the file, column and row)."""
