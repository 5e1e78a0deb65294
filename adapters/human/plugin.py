"""Plugin module: the ``human`` platform and the motion-capture and Kinect readers."""

from stx.plugins import hookimpl


@hookimpl
def stx_platforms():
    from .platform import HumanArm

    return [HumanArm]


@hookimpl
def stx_readers():
    from .readers import READERS

    return list(READERS)
