"""Entry point of the ``stx`` command."""

from __future__ import annotations

import importlib
import os
import pkgutil
import sys
import warnings

import click

from . import commands as _commands

COMMAND_PACKAGE = _commands.__name__


def _command_modules() -> dict:
    """Command name -> module name, from the files in stx/cli/commands (not imported)."""
    return {m.name.replace("_", "-"): f"{COMMAND_PACKAGE}.{m.name}"
            for m in pkgutil.iter_modules(_commands.__path__) if not m.name.startswith("_")}


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def _format_warning(message, category, filename, lineno, line=None) -> str:
    """A warning as one line, ``Warning: ...`` (Python's own format adds the line of
    source that warned)."""
    return f"Warning: {_one_line(message)}\n"


class StxGroup(click.Group):
    """Loads sub-commands on demand; every error is one line on stderr and an exit code.

    Usage errors exit with 2 (click's convention), stx input errors with 2,
    other stx errors (unreachable path, limits, divergence) with 1. Set
    ``STX_DEBUG=1`` to get Python tracebacks instead.
    """

    def list_commands(self, ctx):
        return sorted(_command_modules())

    def get_command(self, ctx, name):
        module = _command_modules().get(name)
        if module is None:
            return None
        return importlib.import_module(module).command

    def main(self, *args, **kwargs):
        python_format = warnings.formatwarning
        if not os.environ.get("STX_DEBUG"):
            warnings.formatwarning = _format_warning
        try:
            return self._main(*args, **kwargs)
        finally:  # a script calling the CLI in-process gets Python's format back
            warnings.formatwarning = python_format

    def _main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        try:
            result = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except click.exceptions.Exit as exc:
            sys.exit(exc.exit_code)
        except click.exceptions.NoArgsIsHelpError as exc:  # bare `stx`: the help, as it is
            click.echo(exc.ctx.get_help(), err=True)
            sys.exit(exc.exit_code)
        except click.ClickException as exc:
            hint = ""
            if isinstance(exc, click.UsageError) and exc.ctx is not None:
                hint = f" (see '{exc.ctx.command_path} --help')"
            click.echo(f"Error: {_one_line(exc.format_message())}{hint}", err=True)
            sys.exit(exc.exit_code)
        except click.Abort:
            click.echo("Aborted.", err=True)
            sys.exit(1)
        except Exception as exc:  # noqa: BLE001 - stx and OS errors become one line
            from stx.core.errors import StxError

            if os.environ.get("STX_DEBUG") or not isinstance(exc, (StxError, OSError)):
                raise
            message = _one_line(exc) or type(exc).__name__
            if isinstance(exc, OSError) and exc.filename is not None:
                message = f"{exc.filename}: {exc.strerror or message}"
            click.echo(f"Error: {message}", err=True)
            sys.exit(exc.exit_code if isinstance(exc, StxError) else 2)
        if not standalone_mode:
            return result
        sys.exit(result if isinstance(result, int) else 0)


@click.group(cls=StxGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="stx", prog_name="stx")
def main():
    """stx: transfer motion skills between robots.

    A demonstrated motion (human motion capture, or another robot's program)
    is learned as a compact code and reproduced on a different robot as a
    program its controller runs. Units: metres, radians, seconds.
    """
