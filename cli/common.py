"""Helpers shared by the sub-commands: platforms from names, JSON output, value lists."""

from __future__ import annotations

import json
import math

import click


def registry():
    """The plugin registry (built-ins and installed plugins)."""
    from stx.plugins.registry import load_registry

    return load_registry()


def parse_params(values) -> dict:
    """``KEY=VALUE`` strings to a dict; values are JSON when they parse, else strings."""
    params = {}
    for item in values:
        key, sep, raw = item.partition("=")
        if not sep or not key:
            raise click.BadParameter(f"{item!r} is not KEY=VALUE", param_hint="--param")
        try:
            params[key] = json.loads(raw)
        except json.JSONDecodeError:
            params[key] = raw
    return params


def make_platform(name: str, params=()):
    """Instantiate platform ``name`` with ``--param`` values; bad parameters are usage errors."""
    reg = registry()
    info = reg.platform_info(name)
    try:
        return info.cls(**parse_params(params))
    except TypeError as exc:
        raise click.BadParameter(f"platform {info.name!r}: {exc}", param_hint="--param") from None


def parse_floats(tokens, count: int | None, what: str, hint: str) -> list:
    """Numbers given as one or more comma- or space-separated tokens."""
    text = ",".join(tokens)
    parts = [p for p in text.replace(" ", ",").split(",") if p]
    values = []
    for p in parts:
        try:
            v = float(p)
        except ValueError:
            raise click.BadParameter(f"{p!r} is not a number", param_hint=hint) from None
        if not math.isfinite(v):
            raise click.BadParameter(f"{p!r} is not a finite number", param_hint=hint)
        values.append(v)
    if count is not None and len(values) != count:
        raise click.BadParameter(f"{what} needs {count} values, got {len(values)}", param_hint=hint)
    return values


def echo_json(obj) -> None:
    """One JSON object on stdout."""
    click.echo(json.dumps(obj))


param_option = click.option(
    "--param", "-p", "params", multiple=True, metavar="KEY=VALUE",
    help="Platform parameter (repeatable), e.g. -p tool_length=0.28.")


def _cell(ctx, param, bounds):
    """The ``--cell`` bounds as a :class:`stx.core.cell.Cell`, or None without any."""
    if not bounds:
        return None
    from stx.core.cell import Cell

    return Cell.parse(bounds)


cell_option = click.option(
    "--cell", "cell", multiple=True, metavar="BOUND", callback=_cell,
    help="A side of the box the arm must stay inside, metres in the robot's base frame, "
         "e.g. --cell 'z>=0.05' (quoted for the shell; repeatable).")


class Progress:
    """A ``progress(done, total, label)`` callback drawing click progress bars on stderr."""

    def __init__(self, enabled: bool = True):
        self.enabled = enabled
        self._bar = None
        self._label = None
        self._done = 0
        self._finished = None  # the label of the bar that last ran to its end

    def __call__(self, done: int, total: int, label: str = "") -> None:
        if not self.enabled:
            return
        if self._bar is None and done >= total and label == self._finished:
            return  # "done" again for a bar already drawn to its end: not a new bar
        if self._bar is None or label != self._label:
            self.close()
            self._bar = click.progressbar(length=max(int(total), 1), label=label or "working",
                                          file=click.get_text_stream("stderr"))
            self._bar.__enter__()
            self._label, self._done = label, 0
        self._bar.update(max(int(done) - self._done, 0))
        self._done = int(done)
        if done >= total:
            self.close()
            self._finished = label

    def close(self) -> None:
        if self._bar is not None:
            self._bar.__exit__(None, None, None)
            self._bar = None
