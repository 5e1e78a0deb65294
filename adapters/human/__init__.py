"""The human arm: CMU ASF/AMC motion capture and Kinect v1 skeletons as the ``human`` platform.

* :class:`HumanArm` (platform ``human``): the right arm of an ASF skeleton
  (the subject's, or stx's built-in generic adult), 9 joints, frame at the
  start of the clavicle, y up.
* :func:`read_amc` and the reader classes in :mod:`.readers`: a clip or a
  Kinect recording into a :class:`stx.core.Recording` of that arm.
* :mod:`.asf`, :mod:`.amc`, :mod:`.fk`: the Acclaim formats and whole-skeleton
  forward kinematics; :mod:`.cleaning`: unwrapping, glitch repair, filtering.
"""

from .cmu import read_amc
from .platform import HumanArm

__all__ = ["HumanArm", "read_amc"]
