"""
Exceptions of usv_model.
"""


class UsvModelError(Exception):
    """Base class of every usv_model error."""


class ParameterError(UsvModelError, ValueError):
    """A model parameter is missing, non-finite or outside its physical range."""


class TrialDataError(UsvModelError, ValueError):
    """A trial file or bag cannot be used for identification (names the file, column and rows)."""


class IdentificationError(UsvModelError):
    """The regression cannot give a trustworthy estimate (too short, unexciting, singular)."""
