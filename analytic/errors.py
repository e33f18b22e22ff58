"""Error types of the problem, shared by the reference, the engines and the harness.

Every error a user can cause or meet carries a one-line message that names the
field (or model, or engine) and says what is expected, so that the command-line
interface can print it without a traceback.
"""

from __future__ import annotations


class BearingError(Exception):
    """Base class of every error this project raises on purpose."""


class CaseError(BearingError, ValueError):
    """A case field is missing, unknown, of the wrong dimension or non-physical."""

    def __init__(self, field: str, message: str):
        self.field = field
        super().__init__(f"{field}: {message}")


class UnknownModel(BearingError, KeyError):
    """A model or engine name that no registry knows."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0])


class EngineUnavailable(BearingError, ImportError):
    """An engine whose package is not installed (the message says how to install it)."""


class SimulationError(BearingError, RuntimeError):
    """A run that could not be completed (non-finite state, step failure, timeout)."""


class ContactLost(SimulationError):
    """The normal force at the journal-bearing contact reached zero."""
