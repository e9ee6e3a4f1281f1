"""Exceptions (and the one warning) of the foundation-model layer."""

from __future__ import annotations

__all__ = [
    "FoundationModelError",
    "BackendError",
    "RecordingError",
    "RecordingWarning",
    "ReplayError",
    "ModelLoadError",
]


class FoundationModelError(Exception):
    """Base class of every error raised by :mod:`innatecoder.agents.foundation`."""


class BackendError(FoundationModelError):
    """A model server could not answer (after all retries), or answered nonsense."""


class RecordingError(FoundationModelError, ValueError):
    """A recording file is malformed (bad JSON, missing field, unknown prompt id)."""


class RecordingWarning(UserWarning):
    """A recording was usable only in part (its last line was cut off mid-write)."""


class ReplayError(FoundationModelError, LookupError):
    """A replayed request has no (or not enough) recorded answers."""


class ModelLoadError(FoundationModelError, ValueError):
    """A local model file or folder is missing, unreadable or not a model."""
