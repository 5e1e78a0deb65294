"""Plugin module: registers the HP3JC platform."""

from stx.plugins import hookimpl


@hookimpl
def stx_platforms():
    from .platform import MotomanHP3JC

    return [MotomanHP3JC]
