"""Yaskawa Motoman HP3JC: kinematic model (and, later, its IK and INFORM jobs)."""

from .platform import MotomanHP3JC

__all__ = ["MotomanHP3JC"]
