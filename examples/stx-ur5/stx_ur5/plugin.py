"""The plugin module named by the `stx` entry point."""

from stx.plugins import hookimpl


@hookimpl
def stx_platforms():
    from .platform import UR5

    return [UR5]
