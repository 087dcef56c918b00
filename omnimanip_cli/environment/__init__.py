"""The environment protocol: what the pipeline needs from a robot or a simulator."""

from omnimanip_cli.environment.protocol import CameraFrame, Environment, EnvironmentError_, Observation

__all__ = ["CameraFrame", "Environment", "EnvironmentError_", "Observation"]
