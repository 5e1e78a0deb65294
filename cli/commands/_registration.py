"""Helpers shared by ``stx register`` and ``stx chain`` (not a command)."""

import contextlib
import sys

import click


@contextlib.contextmanager
def progress_bar(label: str):
    """A click progress bar on stderr, fed by ``progress(done, total, what)`` callbacks."""
    state = {"bar": None, "done": 0}
    stack = contextlib.ExitStack()

    def progress(done, total, what):
        if state["bar"] is None:
            state["bar"] = stack.enter_context(click.progressbar(
                length=total, label=label, file=sys.stderr,
                item_show_func=lambda item: item))
        bar = state["bar"]
        bar.update(max(0, done - state["done"]), what)
        state["done"] = done
        if done >= total:  # the next registration starts a new bar
            stack.close()
            state["bar"], state["done"] = None, 0

    with stack:
        yield progress


def transform_lines(data: dict, indent: str = "  ") -> list:
    """Text lines for a transform dict (scale, rotation, translation)."""
    import math

    from stx.core.sim3 import Sim3

    angle = math.degrees(Sim3.from_dict(data).rotation_angle())
    rows = [" ".join(f"{v:+.6f}" for v in row) for row in data["rotation"]]
    lines = [f"{indent}scale        {data['scale']:.6g}",
             f"{indent}rotation     {rows[0]}   ({angle:.3f} deg)"]
    lines += [f"{indent}             {r}" for r in rows[1:]]
    lines.append(f"{indent}translation  " + " ".join(f"{v:+.6f}" for v in data["translation"])
                 + " m")
    return lines
