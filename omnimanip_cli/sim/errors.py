"""Exceptions of the simulation package."""

from __future__ import annotations


class SimError(RuntimeError):
    """Base class for every error the simulator raises on purpose."""


class SimConfigError(SimError, ValueError):
    """A bad parameter (elevation, image size, scene file ...); the message names the field."""


class UnknownTaskError(SimError, KeyError):
    """A task id that is not registered; the message lists the known ids."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class SceneMismatchError(SimError):
    """A scene rebuilt from scene.json does not match the parameters stored in it."""
