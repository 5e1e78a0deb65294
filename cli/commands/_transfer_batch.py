"""``stx transfer`` with several clips: one program each, one clip after the other.

Each program goes to its own folder, ``FOLDER/<clip stem>/<NAME>``, so a
job's part files never meet another clip's. Program names stay unique
across the batch (they share one controller's job list): two clips whose
main programs would have the same name are refused before any work, and a
clip whose program (or a part of it) would take a name an earlier clip's
program has is reported as failed and its files removed, before it is
uploaded. A clip that fails is reported and the batch goes on; the exit
code is the largest of the failures' (0 when every clip was written).
"""

from __future__ import annotations

from pathlib import Path

import click

from ..common import echo_json


def transfer_batch(transfer, clips, source: str, target, folder, read_options: dict,
                   options: dict, progress, as_json: bool) -> int:
    """Transfer each of ``clips`` with ``transfer.run(..., **options)`` to ``target`` (a
    platform name or instance); returns the exit code."""
    from stx.core.errors import StxError
    from stx.plugins.transfer import upload_outputs

    from .transfer import default_output, echo_summary

    destinations = _destinations(clips, Path(folder or "."),
                                 transfer.registry.controller(target).formats[0], default_output)
    upload = options.get("upload")
    options = {**options, "upload": None}  # uploaded once its names are known to be unique
    reports, failures, names = [], [], {}
    for number, clip in enumerate(clips, start=1):
        click.echo(f"[{number}/{len(clips)}] {clip}", err=True)
        destination = destinations[clip]
        made = not destination.parent.exists()
        try:
            destination.parent.mkdir(parents=True, exist_ok=True)
            recording = transfer.load(clip, source, **read_options)
            result = transfer.run(recording, target, destination, **options)
            _claim_names(result.outputs, clip, names)
            if upload:
                result.report["uploaded"] = upload_outputs(result.outputs, upload)
        except (StxError, OSError) as exc:
            message = " ".join(str(exc).split()) or type(exc).__name__
            failures.append({"source": str(clip), "error": message,
                             "exit_code": exc.exit_code if isinstance(exc, StxError) else 2})
            click.echo(f"Error: {message if str(clip) in message else f'{clip}: {message}'}",
                       err=True)
            if made and destination.parent.is_dir() and not any(destination.parent.iterdir()):
                destination.parent.rmdir()
            continue
        finally:
            progress.close()
        reports.append(result.report)
        if not as_json:
            echo_summary(result.report)
    if as_json:
        echo_json({"transfers": reports, "failed": failures})
    elif failures:
        click.echo(f"{len(failures)} of {len(clips)} clips failed", err=True)
    return max((f["exit_code"] for f in failures), default=0)


def _destinations(clips, folder: Path, suffix: str, default_output) -> dict:
    """``{clip: FOLDER/<stem>/<NAME>}``; UsageError for a folder with a suffix or two clips
    that would share a folder or a program name."""
    if (folder.suffix or folder.exists()) and not folder.is_dir():
        raise click.UsageError(f"with several clips, -o is a folder, not {folder}")
    destinations, stems, programs = {}, {}, {}
    for clip in clips:
        stem = Path(clip).stem
        name = default_output(clip, suffix)
        for seen, key, what in ((stems, stem, "folder"), (programs, name.upper(), "program")):
            if key in seen:
                raise click.UsageError(f"{seen[key]} and {clip} would both write {what} "
                                       f"{key if what == 'program' else folder / stem}; "
                                       "transfer one of them on its own with -o")
            seen[key] = clip
        destinations[clip] = folder / stem / name
    return destinations


def _claim_names(outputs, clip, names: dict) -> None:
    """Record the program files ``outputs`` as ``clip``'s; if one has the name of an earlier
    clip's, remove them all and raise InputError."""
    from stx.core.errors import InputError

    for path in outputs:
        other = names.get(Path(path).name.upper())
        if other is not None:
            for written in outputs:
                Path(written).unlink(missing_ok=True)
            raise InputError(f"its program {Path(path).name} has the name of one written for "
                             f"{other}; transfer it on its own with another -o")
    names.update({Path(path).name.upper(): clip for path in outputs})
