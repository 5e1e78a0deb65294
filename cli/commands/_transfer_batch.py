"""``stx transfer`` with several clips: one program each, in order or up to --jobs at once.

Each program goes to its own folder, ``FOLDER/<clip stem>/<NAME>``, so a
job's part files never meet another clip's. Program names stay unique
across the batch (they share one controller's job list): two clips whose
main programs would have the same name are refused before any work, and a
clip whose program (or a part of it) would take a name an earlier clip's
program has is reported as failed and its files removed, before it is
uploaded. A clip that fails is reported and the batch goes on; the exit
code is the largest of the failures' (0 when every clip was written).

With ``--jobs N`` the clips are transferred one after the other until one
is written (that one computes what the store lacks, with its progress bars),
then the rest in up to N worker processes (:mod:`stx.plugins.batch`), with
one progress bar over the clips. Their summaries, warnings and errors are
then reported in the clips' order, as without ``--jobs``: each clip's warnings
after its ``[k/N]`` line.
"""

from __future__ import annotations

import sys
from pathlib import Path

import click

from ..common import echo_json


def transfer_batch(transfer, clips, settings, folder, progress, as_json: bool,
                   jobs: int = 1) -> int:
    """Transfer each of ``clips`` with ``transfer`` as ``settings`` (a
    :class:`~stx.plugins.batch.BatchSettings`) say, up to ``jobs`` at once; returns
    the exit code."""
    from dataclasses import replace

    from stx.plugins.batch import fill_store, make_platforms, transfer_clip, transfer_in_workers

    from .transfer import default_output

    destinations = _destinations(clips, Path(folder or "."),
                                 transfer.registry.controller(settings.target).formats[0],
                                 default_output)
    upload = settings.options.get("upload")
    # uploaded once its names are known to be unique
    settings = replace(settings, options={**settings.options, "upload": None})
    batch = _Batch(len(clips), upload, as_json)
    platforms = make_platforms(transfer.registry, settings)  # once, not per clip
    pending = list(clips)
    # what the workers share is made here first, once: the first clip's registrations
    # and dictionary; where that clip cannot be read, clips run here until one is written
    filled = False
    if jobs > 1 and len(pending) > 1:
        try:
            filled = fill_store(transfer, settings, platforms, pending[0])
        finally:
            progress.close()
    while pending and (jobs == 1 or not (filled or batch.reports)):
        clip = pending.pop(0)
        batch.announce(clip)
        try:
            outcome = transfer_clip(transfer, settings, platforms, clip, destinations[clip],
                                    record_warnings=True)
        finally:
            progress.close()
        batch.finish(outcome)
    if pending:
        label = f"transferring {len(pending)} clips, up to {min(jobs, len(pending))} at a time"
        with click.progressbar(length=len(pending), label=label, file=sys.stderr) as bar:
            outcomes = transfer_in_workers(settings, [(c, destinations[c]) for c in pending],
                                           min(jobs, len(pending)),
                                           done=lambda outcome: bar.update(1))
        for outcome in outcomes:
            batch.announce(outcome.clip)
            batch.finish(outcome)
    return batch.close()


class _Batch:
    """What the batch has reported so far: the clips' reports, failures and program names."""

    def __init__(self, total: int, upload, as_json: bool):
        self.total, self.upload, self.as_json = total, upload, as_json
        self.reports, self.failures, self.names = [], [], {}
        self.number = 0

    def announce(self, clip) -> None:
        self.number += 1
        click.echo(f"[{self.number}/{self.total}] {clip}", err=True)

    def finish(self, outcome) -> None:
        """Claim the program's names, upload it and print its summary, or report why not."""
        from stx.core.errors import StxError
        from stx.plugins.transfer import upload_outputs

        from .transfer import echo_summary

        for message in outcome.warnings:
            click.echo(f"Warning: {message}", err=True)
        clip, report = outcome.clip, outcome.report
        if report is not None:
            try:
                _claim_names(outcome.outputs, clip, self.names, outcome.made_folder)
                if self.upload:
                    report["uploaded"] = upload_outputs(outcome.outputs, self.upload)
            except (StxError, OSError) as exc:
                code = exc.exit_code if isinstance(exc, StxError) else 2
                report = None
                outcome = type(outcome)(clip, error=" ".join(str(exc).split()), exit_code=code)
        if report is None:
            message = outcome.error
            self.failures.append({"source": clip, "error": message,
                                  "exit_code": outcome.exit_code})
            click.echo(f"Error: {message if clip in message else f'{clip}: {message}'}",
                       err=True)
            return
        self.reports.append(report)
        if not self.as_json:
            echo_summary(report)

    def close(self) -> int:
        if self.as_json:
            echo_json({"transfers": self.reports, "failed": self.failures})
        elif self.failures:
            click.echo(f"{len(self.failures)} of {self.total} clips failed", err=True)
        return max((f["exit_code"] for f in self.failures), default=0)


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


def _claim_names(outputs, clip, names: dict, made_folder: bool = False) -> None:
    """Record the program files ``outputs`` as ``clip``'s; if one has the name of an earlier
    clip's, remove them all (and their folder, if the batch ``made_folder`` it and it is
    empty then) and raise InputError."""
    from stx.core.errors import InputError
    from stx.plugins.batch import remove_if_empty

    for path in outputs:
        other = names.get(Path(path).name.upper())
        if other is not None:
            for written in outputs:
                Path(written).unlink(missing_ok=True)
            remove_if_empty(Path(outputs[0]).parent, made_folder)
            raise InputError(f"its program {Path(path).name} has the name of one written for "
                             f"{other}; transfer it on its own with another -o")
    names.update({Path(path).name.upper(): clip for path in outputs})
