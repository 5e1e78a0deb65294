"""Plugin module: the ``human`` platform, the motion-capture and Kinect readers, and the
human-to-Baxter registration pair."""

from stx.plugins import hookimpl


@hookimpl
def stx_platforms():
    from .platform import HumanArm

    return [HumanArm]


@hookimpl
def stx_readers():
    from .readers import READERS

    return list(READERS)


@hookimpl
def stx_registration_pairs():
    # thesis section 5.2: the human workspace registered onto Baxter's. The
    # human "raise" (hanging down to overhead) spans more than a robot's
    # limits allow, so only "sweep" and "reach" are matched.
    return [("human", "baxter", ("sweep", "reach"))]
