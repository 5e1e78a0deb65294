"""stx-ur5: the Universal Robots UR5 as an stx platform."""

from .platform import UR5

__all__ = ["UR5"]
