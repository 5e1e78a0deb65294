"""Plugin module: registers the HP3JC platform, its INFORM reader and its controller."""

from stx.plugins import hookimpl


@hookimpl
def stx_platforms():
    from .platform import MotomanHP3JC

    return [MotomanHP3JC]


@hookimpl
def stx_readers():
    from .controller import InformReader

    return [InformReader]


@hookimpl
def stx_controllers():
    from .controller import MotomanController

    return [MotomanController]
