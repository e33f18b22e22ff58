"""The regression jobs' error types: each is one line, and the command line exits 2 on it."""

from __future__ import annotations

from analytic.errors import BearingError


class BaselineError(BearingError):
    """A missing, damaged, hand-edited or mismatched baseline (one line; the CLI exits 2)."""


class MatrixError(BearingError):
    """The engine-matrix machinery failed (a child imported the wrong engine version, bad arguments): exit 2."""
