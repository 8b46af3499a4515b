"""The package's exception for bad input.

``InputError`` marks a mistake of the caller: an unknown or out-of-range option, a scene
parameter, a file that is not the dataset it should be. The command line reports it in one
sentence and exits 2; any other exception is a fault of the code and keeps its traceback. It
subclasses ``ValueError`` so that ``except ValueError`` callers keep working.
"""
from __future__ import annotations


class InputError(ValueError):
    """Bad input: the message names the argument and what is allowed."""


class MissingInputError(InputError, FileNotFoundError):
    """A named input file does not exist (also a ``FileNotFoundError``, for its callers)."""


__all__ = ["InputError", "MissingInputError"]
