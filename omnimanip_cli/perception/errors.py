"""Errors of the perception algorithms; stages turn them into StageFailed with the same message."""

from __future__ import annotations


class PerceptionError(ValueError):
    """The input holds too little to compute the result (no plane, nothing on it, too few points)."""


class NoSupportPlaneError(PerceptionError):
    """No plane with the expected orientation holds enough points."""


class NothingOnPlaneError(PerceptionError):
    """No cluster of points stands on the support plane."""


class TooSparseError(PerceptionError):
    """An instance has too few points for the requested result."""
