"""Helpers shared by the sub-commands: platforms from names, JSON output, value lists."""

from __future__ import annotations

import json
import math
import sys

import click


def registry():
    """The plugin registry (built-ins and installed plugins), one per command: a URDF
    file named as a platform becomes one in it, for the rest of the command."""
    from stx.plugins.registry import load_registry

    context = click.get_current_context(silent=True)
    if context is None:
        return load_registry()
    meta = context.find_root().meta
    if "stx.registry" not in meta:
        meta["stx.registry"] = load_registry()
    return meta["stx.registry"]


def parse_params(values, hint: str = "--param") -> dict:
    """``KEY=VALUE`` strings to a dict; values are JSON when they parse, else a list of
    numbers when they are comma-separated numbers (``pulse_signs=1,1,1,1,1,-1``), else
    strings.

    ``hint`` is the option named in the error for an item without ``=``.
    """
    params = {}
    for item in values:
        key, sep, raw = item.partition("=")
        if not sep or not key:
            raise click.BadParameter(f"{item!r} is not KEY=VALUE", param_hint=hint)
        if key in params:  # the last would silently win
            raise click.BadParameter(f"{key} is given twice", param_hint=hint)
        try:
            params[key] = json.loads(raw)
        except json.JSONDecodeError:
            params[key] = _numbers(raw) if "," in raw else raw
    return params


def _numbers(text: str):
    """``text`` as a list of numbers when each comma-separated part is JSON's number, else
    ``text`` (a string value may hold commas too)."""
    try:
        parts = [json.loads(part) for part in text.split(",")]
    except json.JSONDecodeError:
        return text
    ok = all(isinstance(p, (int, float)) and not isinstance(p, bool) for p in parts)
    return parts if ok else text


def make_platform(name: str, params=(), hint: str = "--param"):
    """Instantiate platform ``name`` with ``KEY=VALUE`` values; bad parameters are usage
    errors naming the option ``hint`` (e.g. ``--to-param``) and the platform."""
    import inspect

    reg = registry()
    info = reg.platform_info(name)
    given = parse_params(params, hint)
    signature = inspect.signature(info.cls)
    named = [n for n, p in signature.parameters.items()
             if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)]
    takes_any = any(p.kind == p.VAR_KEYWORD for p in signature.parameters.values())
    unknown = sorted(set(given) - set(named))
    if unknown and not takes_any:
        raise click.BadParameter(f"platform {info.name!r} has no parameter {unknown[0]!r}; "
                                 f"its parameters: {', '.join(named) or 'none'}",
                                 param_hint=hint)
    try:
        return info.cls(**given)
    except (TypeError, ValueError) as exc:  # an unknown key, or a value of the wrong kind
        raise click.BadParameter(f"platform {info.name!r}: {exc}", param_hint=hint) from None


#: Largest coordinate or angle a point given on the command line may have (metres,
#: radians): a robot cell is metres across; beyond, squares overflow downstream.
MAX_COORDINATE = 1000.0
#: Most potential trajectories a dictionary is learned from (50 tool points each; the
#: thesis uses 10,000): more would take gigabytes.
MAX_TRAJECTORIES = 100_000
#: What the summaries say of a retimed motion with pieces the jerk-limited tracking
#: could not finish (Retimed.stopped_pieces).
STOPPED_PIECES = ("stops at every waypoint on {n} stretch(es) of the path, where the "
                  "jerk-limited tracking did not pass its check: slower than it need be")


class FiniteRange(click.FloatRange):
    """click.FloatRange that also refuses NaN (which compares with no bound) and, unless
    ``infinity`` is allowed, infinities."""

    def __init__(self, *args, infinity: bool = False, **kwargs):
        super().__init__(*args, **kwargs)
        self.infinity = infinity

    def convert(self, value, param, ctx):
        rv = super().convert(value, param, ctx)
        if math.isnan(rv) or (math.isinf(rv) and not self.infinity):
            self.fail(f"{rv!r} is not a finite number", param, ctx)
        return rv


def plot_path(ctx, param, value):
    """Click callback for --plot: a .png file in a folder that exists or can be made,
    checked before any work (so a bad --plot does not leave the main output behind)."""
    import os
    from pathlib import Path

    if value is None:
        return None
    path = Path(str(value))
    if not str(value).strip() or path.suffix.lower() != ".png" \
            or str(value).endswith(("/", os.sep)):
        raise click.BadParameter(f"{str(value)!r} is not a .png file")
    folder = next((p for p in path.absolute().parents if p.exists()), None)
    if folder is None or not folder.is_dir() or not _can_write_in(folder):
        raise click.BadParameter(f"cannot write {value}: {folder} is not a writable folder")
    import importlib.util

    if importlib.util.find_spec("matplotlib") is None:  # found, not imported: --help stays fast
        raise click.BadParameter("drawing needs matplotlib: pip install 'stx[plot]'")
    return value


def _can_write_in(folder) -> bool:
    """Whether a file can be made in ``folder``: tried, since permissions alone do not tell
    (root passes ``os.access`` on read-only and virtual file systems such as /sys)."""
    import os
    import tempfile

    if not os.access(folder, os.W_OK | os.X_OK):
        return False
    try:
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".stx-probe-"):
            return True
    except OSError:
        return False


def nonempty_path(ctx, param, value):
    """Click callback: an empty path ('') is refused rather than taken as this folder."""
    if value is not None and not str(value).strip():
        raise click.BadParameter("an empty path; leave the option out for the default")
    return value


def output_path(ctx, param, value):
    """Click callback for an output file (or a batch's folder): not empty, and in a folder
    that exists or can be made and can be written in, checked before any work (a
    program refused after minutes of retiming for a read-only folder, or a parent
    that is a file, would waste them)."""
    from pathlib import Path

    value = nonempty_path(ctx, param, value)
    if value is None:
        return None
    path = Path(str(value)).absolute()
    existing = next(p for p in (path, *path.parents) if p.exists())
    if existing != path and not existing.is_dir():
        raise click.BadParameter(f"cannot write {value}: {existing} is a file, not a folder")
    folder = existing if existing.is_dir() else existing.parent
    if not _can_write_in(folder):
        raise click.BadParameter(f"cannot write {value}: {folder} is not a writable folder")
    return value


def distinct_files(**files) -> None:
    """UsageError when two of ``files`` (option name -> path, None when not given) are one
    file: an output written over the input it is made from, or over another output."""
    import os
    from pathlib import Path

    seen = {}
    for option, path in files.items():
        if path is None:
            continue
        key = os.path.normcase(os.path.realpath(Path(str(path))))
        if key in seen:
            raise click.UsageError(f"{seen[key]} and {option} are the same file ({path})")
        seen[key] = option


def refuse_unused(ctx, names, because: str) -> None:
    """UsageError when any option ``names`` (parameter names) was given on the command
    line although ``because`` says it would have no effect (an option silently ignored
    would let a user believe it was applied)."""
    from click.core import ParameterSource

    for param in ctx.command.params:
        if param.name in names and \
                ctx.get_parameter_source(param.name) == ParameterSource.COMMANDLINE:
            option = next((o for o in param.opts if o.startswith("--")), param.opts[0])
            raise click.UsageError(f"{option} has no effect {because}")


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
        if abs(v) > MAX_COORDINATE:
            raise click.BadParameter(f"{p!r} is beyond +-{MAX_COORDINATE:g} (metres or "
                                     "radians)", param_hint=hint)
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
                                          file=sys.stderr)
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
