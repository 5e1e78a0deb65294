"""Plugin module: the Baxter right-arm platform, its controller and its file readers."""

from stx.plugins import hookimpl


@hookimpl
def stx_platforms():
    from .platform import BaxterRightArm

    return [BaxterRightArm]


@hookimpl
def stx_controllers():
    from .controller import BaxterController

    return [BaxterController]


@hookimpl
def stx_readers():
    from .readers import BaxterPlaybackReader, BaxterTrajectoryJsonReader

    return [BaxterPlaybackReader, BaxterTrajectoryJsonReader]
