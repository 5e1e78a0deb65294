"""Several clips transferred at once, each in a worker process (``stx transfer --jobs N``).

A transfer is CPU-bound Python (the retimer's control loop above all), so
clips run in separate processes, one :class:`~.transfer.Transfer` per worker.
What a worker needs travels as a :class:`BatchSettings` of names and plain
values: platforms are made again in the worker from their names and
parameters, because a URDF file's platform is a class made at run time and
does not pickle. Workers are spawned, not forked, so that no thread pool of
the parent (BLAS, CasADi) is copied mid-work.

A worker reports a :class:`ClipOutcome`: the transfer's report, or the failed
clip's one-line message and exit code, and the warnings it gave, so that the
caller reports every clip in order. The store (dictionaries, registrations)
is shared: its files are written atomically, so two workers that compute the
same registration write the same file twice, never half of one.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from pathlib import Path

from stx.core.errors import StxError


@dataclass(frozen=True)
class BatchSettings:
    """How each clip of a batch is transferred.

    Attributes
    ----------
    target : str
        The target platform as given (a name, or a URDF file).
    target_params : dict
        Its parameters (empty: the registry's instance).
    source : str or None
        Whose motion the clips are (None: each reader's default, human).
    model : str or None
        Platform the recordings are read with when ``model_params`` are given.
    model_params : dict
        Parameters of that model (empty: the reader's default model).
    read_options : dict
        :meth:`Transfer.load` keywords: ``asf``, ``fps``, ``raw``, ``dictionary``.
    options : dict
        :meth:`Transfer.run` keywords (``upload`` is the caller's, after the batch).
    store : str
        Store root, the same for every worker.
    dictionary_params : dict
        How a dictionary learned on first use is learned.
    """

    target: str
    source: str | None = None
    target_params: dict = field(default_factory=dict)
    model: str | None = None
    model_params: dict = field(default_factory=dict)
    read_options: dict = field(default_factory=dict)
    options: dict = field(default_factory=dict)
    store: str | None = None
    dictionary_params: dict = field(default_factory=dict)


@dataclass(frozen=True)
class ClipOutcome:
    """One clip's transfer: ``report`` (None if it failed), else ``error`` (one line) and
    ``exit_code``; ``warnings`` are the messages the transfer warned with, in order;
    ``made_folder``: the program's folder did not exist before (to remove with the
    program if it is refused after all)."""

    clip: str
    report: dict | None = None
    error: str | None = None
    exit_code: int = 0
    warnings: tuple = ()
    made_folder: bool = False

    @property
    def outputs(self) -> list:
        return [] if self.report is None else list(self.report["outputs"])


def transfer_clip(transfer, settings: BatchSettings, platforms, clip, destination: Path,
                  record_warnings: bool = False) -> ClipOutcome:
    """Transfer ``clip`` with ``transfer`` (a Transfer) as ``settings`` say, to
    ``destination`` (its folder is made, and removed again if the clip fails and
    leaves it empty). stx and OS errors become the outcome's error.

    ``platforms`` is :func:`make_platforms`' ``(target, model)``, made once per process.

    ``record_warnings``: collect the warnings in the outcome instead of letting them
    through (a worker's, whose stderr would interleave with the others').
    """
    with warnings.catch_warnings(record=record_warnings) as caught:
        destination = Path(destination)
        made = not destination.parent.exists()
        try:
            destination.parent.mkdir(parents=True, exist_ok=True)
            target, model = platforms
            read_options = dict(settings.read_options)
            if model is not None:
                read_options["model"] = model
            recording = transfer.load(clip, settings.source, **read_options)
            result = transfer.run(recording, target, destination, **settings.options)
            outcome = ClipOutcome(str(clip), report=result.report, made_folder=made)
        except (StxError, OSError) as exc:
            message = " ".join(str(exc).split()) or type(exc).__name__
            if isinstance(exc, OSError) and exc.filename is not None:
                message = f"{exc.filename}: {exc.strerror or message}"
            outcome = ClipOutcome(str(clip), error=message,
                                  exit_code=exc.exit_code if isinstance(exc, StxError) else 2)
            remove_if_empty(destination.parent, made)
        except BaseException:  # interrupted (Ctrl-C): no empty folder is left either
            remove_if_empty(destination.parent, made)
            raise
    if caught:
        outcome = ClipOutcome(outcome.clip, outcome.report, outcome.error, outcome.exit_code,
                              tuple(" ".join(str(w.message).split()) for w in caught),
                              outcome.made_folder)
    return outcome


def fill_store(transfer, settings: BatchSettings, platforms, clip) -> bool:
    """Make in this process what transferring ``clip`` as ``settings`` say takes from
    the store (:meth:`~.transfer.Transfer.prepare`: registrations, the dictionary), with
    the progress bars, so that the workers find it made. False where ``clip`` cannot be
    read or its chain not made: it is then transferred here, and its error reported as
    that clip's."""
    target, model = platforms
    read_options = dict(settings.read_options)
    if model is not None:
        read_options["model"] = model
    try:
        recording = transfer.load(clip, settings.source, **read_options)
        transfer.prepare(recording, target, **settings.options)
    except (StxError, OSError):
        return False
    return True


def remove_if_empty(folder: Path, made: bool) -> None:
    """Remove ``folder`` if this batch ``made`` it and it is empty."""
    if made and folder.is_dir() and not any(folder.iterdir()):
        folder.rmdir()


def make_platforms(registry, settings: BatchSettings):
    """(target, model): the target as a name or parametrized instance, and the reading
    model (None: the reader's default)."""
    target = settings.target
    if settings.target_params:
        target = registry.platform_info(target).cls(**settings.target_params)
    model = None
    if settings.model_params:
        model = registry.platform_info(settings.model).cls(**settings.model_params)
    return target, model


def transfer_in_workers(settings: BatchSettings, jobs, workers: int, done=None) -> list:
    """Transfer each ``(clip, destination)`` of ``jobs`` in up to ``workers`` processes.

    ``done(outcome)`` is called as each clip ends, in the order they end. Returns the
    ClipOutcomes in the order of ``jobs``.
    """
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    context = multiprocessing.get_context("spawn")
    outcomes = {}
    # the largest files first, so that a long clip does not run alone at the end
    order = sorted(range(len(jobs)), key=lambda i: -_size(jobs[i][0]))
    with ProcessPoolExecutor(max_workers=workers, mp_context=context,
                             initializer=_start_worker, initargs=(settings,)) as pool:
        futures = {pool.submit(_transfer_in_worker, str(jobs[i][0]), str(jobs[i][1])): i
                   for i in order}
        for future in as_completed(futures):
            outcome = future.result()
            outcomes[futures[future]] = outcome
            if done is not None:
                done(outcome)
    return [outcomes[index] for index in range(len(jobs))]


def _size(clip) -> int:
    """The clip file's size in bytes (0 if it cannot be read: it fails in its worker)."""
    try:
        return Path(clip).stat().st_size
    except OSError:
        return 0


_WORKER = {}  # the worker process's Transfer, settings and platforms (one each per process)


def _start_worker(settings: BatchSettings) -> None:
    from .registry import load_registry
    from .transfer import Transfer

    registry = load_registry()
    _WORKER["settings"] = settings
    _WORKER["platforms"] = make_platforms(registry, settings)
    _WORKER["transfer"] = Transfer(registry, store=settings.store,
                                   dictionary_params=settings.dictionary_params)


def _transfer_in_worker(clip: str, destination: str) -> ClipOutcome:
    return transfer_clip(_WORKER["transfer"], _WORKER["settings"], _WORKER["platforms"], clip,
                         Path(destination), record_warnings=True)
