"""Errors of the robot model."""

from __future__ import annotations

from omnimanip_cli.environment.protocol import EnvironmentError_


class IKError(EnvironmentError_):
    """An end-effector target the inverse kinematics could not reach (residuals in the message)."""
