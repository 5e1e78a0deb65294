"""Plugin module: registers the Baxter right-arm platform."""

from stx.plugins import hookimpl


@hookimpl
def stx_platforms():
    from .platform import BaxterRightArm

    return [BaxterRightArm]
