"""stx.plugins: the pluggy registry that assembles platforms and transfer chains.

Plugin authors need :data:`hookimpl`::

    from stx.plugins import hookimpl

    @hookimpl
    def stx_platforms():
        return [MyRobot]
"""

import pluggy

hookimpl = pluggy.HookimplMarker("stx")

__all__ = ["hookimpl", "load_registry"]


def load_registry(*args, **kwargs):
    """See :func:`stx.plugins.registry.load_registry`."""
    from .registry import load_registry as _load

    return _load(*args, **kwargs)
