"""Plugin module: registers the HP3JC platform, its INFORM reader, its controller and
its registration with Baxter."""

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


@hookimpl
def stx_registration_pairs():
    # thesis section 5.2: the HP3JC's workspace registered onto Baxter's
    return [("motoman", "baxter", ("sweep", "reach", "raise"))]
