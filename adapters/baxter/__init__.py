"""Rethink Baxter right arm: kinematic model (and, later, its IK and playback files)."""

from .platform import BaxterRightArm

__all__ = ["BaxterRightArm"]
