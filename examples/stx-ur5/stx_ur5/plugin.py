"""The plugin module named by the `stx` entry point."""

from stx.plugins import hookimpl


@hookimpl
def stx_platforms():
    from .platform import UR5

    return [UR5]


@hookimpl
def stx_registration_pairs():
    # registered onto Baxter by the standard motions stx builds from the chain; the
    # human reaches the UR5 through Baxter (stx chain --from human --to ur5)
    return [("ur5", "baxter")]
