"""The transfer pipeline: a demonstration on one platform becomes another platform's program.

The default path is the thesis's (chapter 3): encode the source path with
the source platform's motion dictionary, decode the codes with DMPs (towards
a new goal if asked), map the result through the registration chain into the
target's base frame, solve IK, retime within the target's limits, write the
target's program, read it back and measure how far its tool path strays from
the registered target path. ``direct=True`` skips the dictionary (the
thesis's "direct transfer" baseline).

Python use::

    from stx.plugins.transfer import Transfer

    t = Transfer()
    demo = t.load("13_17.amc", platform="human")
    result = t.run(demo, "motoman", "BOXING.JBI", via=["baxter"])
    print(result.report["max_deviation"])
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from stx.core.errors import InputError, LimitError, StxError, UnreachableError
from stx.core.path import CartesianPath
from stx.core.recording import Recording
from stx.core.sim3 import Sim3

from .excursion import MAX_EXCURSION, PathDistance, check_excursion, largest_step
from .skill_source import decode_coded, is_skill_file, load_skill
from .transfer_checks import LONGEST_SOURCE, ORIENTATIONS, check_settings, checked_options, \
    transferable

__all__ = ["LONGEST_SOURCE", "ORIENTATIONS", "Transfer", "TransferResult",
           "check_source_program", "is_skill_file", "retime_for", "upload_outputs",
           "written_deviation"]

#: Windows a transfer codes the demonstration in: half-overlapping, the longest
#: of these durations (seconds) whose skill meets the tolerance. Decoded windows
#: are cross-faded where they overlap; without overlap each join is a small kink
#: a robot must slow down for (benchmarks/bench_rate_distortion.py --smoothness:
#: on the built-in demonstration the decoded path's peak acceleration is 6.9
#: times the source's with 0.3 s windows and no overlap, 1.9 with 0.3/0.15 and
#: 1.2 with 0.5/0.25; the HP3JC job's time scale 1.85, 1.20 and 1.03). Fast
#: motions need the short windows to stay within the tolerance (13_17: 4.7 mm
#: RMSE with 0.5/0.25 against 1.1 mm with 0.3/0.15).
CODING_WINDOWS = (0.5, 0.3)


@dataclass
class TransferResult:
    """What :meth:`Transfer.run` made.

    report : dict, JSON-ready summary (see :meth:`Transfer.run`).
    outputs : list of Path, the files written (main program first).
    target_path : CartesianPath, the registered path in the target's base frame.
    trajectory : JointTrajectory, the retimed joint motion that was written.
    transform : Sim3, source frame -> target base frame, as applied.
    platform : the target platform instance.
    deviation : ndarray (n,), metres from each point of ``target_path`` to the tool
        path of the program as written (read back), or None.
    """

    report: dict
    outputs: list
    target_path: CartesianPath
    trajectory: object
    transform: Sim3
    platform: object
    deviation: np.ndarray | None = None


class Transfer:
    """Loads demonstrations, builds chains and transfers skills between platforms.

    Parameters
    ----------
    registry : stx.plugins.registry.Registry, optional
        Platforms, readers and controllers (default: built-ins and installed plugins).
    store : path, optional
        Where registrations and dictionaries are cached (default ``$STX_HOME``).
    progress : callable(done, total, label), optional
        Told about long steps (registration, dictionary learning).
    dictionary_params : dict, optional
        Learning parameters of dictionaries learned on first use
        (``n_trajectories``, ``n_bases``, ``seed``; default the thesis's 10,000 and 25).
    """

    def __init__(self, registry=None, store=None, progress=None, dictionary_params=None):
        if registry is None:
            from .registry import load_registry

            registry = load_registry()
        self.registry = registry
        self.store = None if store is None else Path(store).expanduser()
        self.progress = progress
        self.dictionary_params = dict(dictionary_params or {})

    # -- sources ----------------------------------------------------------------
    def load(self, clip=None, platform: str | None = None, model=None, dictionary=None,
             **options) -> Recording:
        """A demonstration: ``clip`` read by the reader that claims it, or the
        built-in demonstration when ``clip`` is None (human only).

        ``platform`` is whose motion it is: default ``human``, or for a skill
        file (``.stx``, what ``stx encode`` writes) the platform it names; the
        skill's codes are then what the transfer decodes (``Recording.coded``).
        ``model`` is the source platform's instance to read it with (default: the
        registry's, with its default parameters; a skill's own, when it records
        them). ``dictionary`` is a skill file's MotionDictionary, when it is neither
        beside it nor in the store (recordings are coded by :meth:`run`).
        ``options`` go to the reader (``asf``, ``fps``, ``raw`` for motion capture).
        """
        for what, file in (("a clip", clip), ("an ASF", options.get("asf"))):
            if file is None:
                continue
            if not isinstance(file, (str, os.PathLike)):
                raise InputError(f"{what} is a file's path, got {file!r}")
            if not Path(file).is_file():
                raise InputError("no such file" if not Path(file).exists() else
                                 "is not a file", source=file)
        if clip is not None:
            if is_skill_file(clip):
                return load_skill(self.registry, self.store, Path(clip), platform, model,
                                  options, dictionary)
        name = self.registry.platform_info(platform or "human").name
        if clip is None:
            if name != "human":
                raise InputError(f"the built-in demonstration is a human one; give a "
                                 f"{name} program to transfer from {name}")
            from stx.adapters.human.demo import builtin_demonstration

            asf = options.get("asf")
            if model is None and asf:
                model = self.registry.platform("human", asf=asf)
            return builtin_demonstration(model)
        reader = self.registry.reader_for(clip, platform_name=name)
        options = {k: v for k, v in options.items() if v is not None and v is not False}
        human_only = [k for k in ("asf", "fps", "raw") if k in options]
        if human_only and getattr(reader, "platform_name", "human") != "human":
            # a program's own time stamps and joints: these would be ignored silently
            raise InputError(f"a {reader.platform_name} program takes no "
                             f"{', '.join('--' + k for k in human_only)}: "
                             f"{'they apply' if len(human_only) > 1 else 'it applies'} to "
                             f"recordings of a person", source=clip)
        declared = getattr(reader, "options", None)
        unknown = sorted(set(options) - set(declared)) if declared is not None else []
        if unknown:
            takes = f" (it takes {', '.join(declared)})" if declared else " (it takes none)"
            raise InputError(f"the {reader.name} reader takes no option "
                             f"{', '.join(map(repr, unknown))}{takes}", source=clip)
        if model is not None:
            options["platform"] = model
        recording = transferable(reader.read(Path(clip), **options), clip)
        if recording.joints is not None and self.registry.drives(recording.platform):
            check_source_program(recording, self.source_platform(recording))
        return recording

    @staticmethod
    def platform_of(clip) -> str | None:
        """The platform a skill file names, else None (the file does not say)."""
        from stx.core.dictionary.skillfile import read_skill

        return read_skill(clip).platform if is_skill_file(clip) else None

    def source_platform(self, recording: Recording):
        """The platform model the recording's path was computed with."""
        params = dict(recording.notes.get("platform_parameters", {}))
        return self.registry.platform(recording.platform, **params)

    def _fraction_progress(self, label: str):
        """``progress(fraction)`` reporting to ``self.progress`` under ``label``, or None."""
        if self.progress is None:
            return None
        return lambda fraction: self.progress(int(1000 * fraction), 1000, label)

    # -- registration -------------------------------------------------------------
    def chain(self, source, target, via: Sequence[str] = ()):
        """``(source2target Sim3, ChainReport)`` along the best chain of registrations."""
        from .chains import transform_between

        return transform_between(self.registry, source, target, store=self.store, via=via,
                                 progress=self.progress)

    def prepare(self, recording: Recording, target, *, direct: bool = False,
                via: Sequence[str] = (), dictionary=None, **_run_options) -> None:
        """Compute, or load, what :meth:`run` of ``recording`` to ``target`` takes from
        the store: the chain of registrations and, on the dictionary path (no
        ``direct``, no ``dictionary`` of the caller's, not a skill's codes), the source
        platform's dictionary, each learned with the progress bars on first use. A
        batch does this once before its workers start, so that they find them made.
        Takes :meth:`run`'s keywords and ignores the others."""
        source = self.source_platform(recording)
        self.chain(source, self.target_platform(target), via)
        if not direct and dictionary is None and recording.coded is None:
            self.stored_dictionary(source)

    def target_platform(self, target):
        """``target`` as a platform instance (a name is the registry's)."""
        return self.registry.platform(target) if isinstance(target, str) else target

    def stored_dictionary(self, platform):
        """``platform``'s dictionary from the store, learned on first use (with progress)."""
        from stx.core.dictionary.store import load_or_learn

        label = f"learning the {platform.name} dictionary"
        progress = None if self.progress is None else \
            (lambda done, total: self.progress(done, total, label))
        return load_or_learn(platform, store=self.store, progress=progress,
                             **self.dictionary_params)

    # -- the dictionary path ----------------------------------------------------------
    def reproduce(self, recording: Recording, platform, goal=None, nnz=None, tol_mm=None,
                  dictionary=None):
        """The recording's path coded on the platform's dictionary (``dictionary``, a
        MotionDictionary of that platform, else the store's, learned on first use) and
        decoded with DMPs (towards ``goal``, metres in the source frame). Returns
        (CartesianPath, notes)."""
        from stx.core.dictionary.skill import DEFAULT_TOLERANCE, decode_skill, encode_path

        if isinstance(platform, str):  # a name, as elsewhere in the API
            platform = self.registry.platform(platform)
        if self.registry.platform_info(recording.platform).name != platform.name:
            raise InputError(f"the recording is {recording.platform!r}'s, not "
                             f"{platform.name!r}'s", source=recording.source)
        if recording.coded is not None:
            if dictionary is not None and dictionary.id != recording.coded[1].id:
                raise InputError(f"the skill was coded with dictionary {recording.coded[1].id}, "
                                 f"not {dictionary.id}", source=recording.source)
            return decode_coded(recording, goal, nnz, tol_mm)
        if dictionary is not None:
            if dictionary.platform and dictionary.platform != platform.name:
                raise InputError(f"dictionary {dictionary.id} is for platform "
                                 f"{dictionary.platform!r}, not the source's {platform.name!r}")
        else:
            dictionary = self.stored_dictionary(platform)
        tol = None if nnz is not None else (DEFAULT_TOLERANCE if tol_mm is None else tol_mm / 1000)
        for window in CODING_WINDOWS if nnz is None else CODING_WINDOWS[-1:]:
            skill = encode_path(recording.path, dictionary, nnz=nnz, tol=tol, window=window,
                                overlap=window / 2)
            if nnz is not None or skill.stats["rmse"] <= tol:
                break
        decoded = decode_skill(skill, dictionary, goal=goal)
        error = np.linalg.norm(decoded.positions - recording.path.positions, axis=1) \
            if goal is None and len(decoded) == len(recording.path) else None
        notes = {"dictionary": dictionary.id, "codes": int(skill.support.sum()),
                 "window": window, "overlap": window / 2,
                 "windows": int(skill.support.shape[0]),
                 "reconstruction_rmse": None if error is None else float(np.sqrt(np.mean(error ** 2))),
                 "reconstruction_max": None if error is None else float(error.max())}
        # frame for frame, the decoded path keeps what else the source's has
        decoded = recording.path.replace(t=decoded.t, positions=decoded.positions) \
            if len(decoded) == len(recording.path) else decoded
        return decoded, notes

    # -- the whole transfer ---------------------------------------------------------------
    def run(self, recording: Recording, target, output, *, direct: bool = False, goal=None,
            via: Sequence[str] = (), orientation: str | None = None, fit_workspace: bool = False,
            nnz: int | None = None, tol_mm: float | None = None, speed_scale: float = 1.0,
            upload: str | None = None, cell=None, dictionary=None,
            max_excursion: float | None = MAX_EXCURSION, **write_options) -> TransferResult:
        """Transfer ``recording`` to platform ``target`` and write ``output``.

        Parameters
        ----------
        target : str or platform instance
        output : path; its suffix picks the program format (``.JBI``, ``.csv``, ``.json``).
        direct : skip the dictionary and DMPs.
        goal : (3,) metres in the target's base frame, the skill's new end point.
        via : platforms the chain must pass through.
        orientation : ``source`` (the source's tool orientation mapped through
            the chain), ``fixed`` (one tool orientation) or ``free`` (keep away
            from joint limits); default ``source`` when the source has
            orientations, else ``fixed``.
        fit_workspace : scale and shift the path until the arm reaches all of
            it, instead of failing with the reachability report. With a goal, the
            path is scaled about the goal, which stays put (the largest factor the
            IK serves); only where none fits is it moved, the goal with it, and a
            warning says why.
        nnz, tol_mm : the coding budget (non-zero codes per window, or error
            tolerance in millimetres).
        speed_scale : in (0, 1], scales the target's velocity limits down
            (acceleration by its square, jerk by its cube).
        upload : ``ftp://HOST/PATH`` to send the program to (INFORM jobs).
        dictionary : MotionDictionary of the source platform to code with (default the
            store's, learned on first use).
        cell : :class:`~stx.core.cell.Cell`, optional: a box in the target's base
            frame the arm must stay inside (:mod:`stx.plugins.cell_ik`); frames
            that leave it count as out of reach, and the program is checked
            against it before it is written and as written.
        max_excursion : metres, or None for no bound: a program whose tool would
            leave the target path by more than this (an arm changing posture, a
            joint turning fast between close frames) is not written, LimitError
            (:mod:`stx.plugins.excursion`); checked on the retimed motion before it
            is written and on the program as written.

        Returns a TransferResult whose report has ``frames``,
        ``reachable_fraction``, ``worst_distance`` (m), ``time_scale``, ``stops``
        (waypoints between the first and the last where the motion comes to rest)
        and ``stop_times`` (when, s), with a goal ``goal`` (m, target's base frame),
        ``max_deviation`` (m: the farthest the program's tool path and the target path
        are apart, either way), ``rms_deviation`` (m: RMS of the target points' distances
        to the tool path), ``excursion`` (``max``, m: the farthest the tool path leaves
        the target path, and ``t``, s: when, in the program), ``transform`` (scale,
        rotation, translation actually applied), ``path`` (the chain),
        ``outputs``, with a cell ``cell`` (the written program's
        :class:`~stx.core.cell.CellReport`), and after a fit ``fit_workspace`` (what
        it did) and with a goal ``goal_miss`` (m: how far the fitted path ends from it).
        """
        transferable(recording, recording.source or "the recording")
        orientation = checked_options(recording, direct, goal, dictionary, orientation)
        check_settings(direct=direct, fit_workspace=fit_workspace, nnz=nnz, tol_mm=tol_mm,
                        speed_scale=speed_scale, goal=goal, cell=cell,
                        max_excursion=max_excursion)
        src_platform = self.source_platform(recording)
        dst_platform = self.target_platform(target)
        controller = self.registry.controller(dst_platform)
        solver = controller  # the IK, and with a cell the IK that keeps the arm inside it
        if cell is not None:
            from .cell_ik import CellIK

            solver = CellIK(controller, cell)
        if hasattr(controller, "check_destination"):  # a bad name fails now, not after the work
            controller.check_destination(output, **write_options)
        if upload:  # so does a bad address (the program would be written, then not sent)
            from stx.adapters.motoman.upload import parse_ftp_url

            parse_ftp_url(upload)
        source2target, chain_report = self.chain(src_platform, dst_platform, via)
        path = recording.path
        report = {"source": recording.source, "from": src_platform.name,
                  "to": dst_platform.name, "path": chain_report.path,
                  "chain": chain_report.to_dict(), "orientation": orientation,
                  "method": "direct" if direct else "dictionary"}
        goal_source = None
        if goal is not None:
            goal_source = source2target.inverse().apply(np.asarray(goal, dtype=float))
            report["goal"] = [float(v) for v in goal]
        if not direct:
            path, notes = self.reproduce(recording, src_platform, goal_source, nnz, tol_mm,
                                         dictionary)
            report.update(notes)
        # the source's hand frame as the target's tool frame (R T(R_i) offset = T(R_i offset)),
        # so the fit below and the IK see the same orientations
        if path.orientations is not None:
            path = path.replace(orientations=path.orientations @ chain_report.chain.tool_offset)

        def registered(transform: Sim3) -> CartesianPath:
            return path.transformed(transform, dst_platform.name)

        target_path = registered(source2target)
        try:
            joints, ik = solver.ik(target_path, orientation=orientation)
        except UnreachableError as exc:
            if not fit_workspace:
                raise
            progress = self._fraction_progress(f"fitting the path into {dst_platform.name}'s "
                                               + ("cell" if cell is not None else "workspace"))
            from .fit import fit_path, fit_path_to_goal

            known = getattr(exc, "report", None)
            if goal is None:
                source2target, fit = fit_path(controller, solver, path, registered,
                                              source2target, orientation, known, progress)
            else:  # scaled about the goal where that fits, else moved with the rest
                source2target, fit, unkept = fit_path_to_goal(
                    controller, solver, path, registered, source2target, orientation, goal,
                    known, progress)
            report["fit_workspace"] = {**fit.to_dict(), "message": fit.message()}
            target_path = registered(source2target)
            joints, ik = solver.ik(target_path, orientation=orientation)
            ik = {**ik, "reachable_fraction": fit.before.reachable_fraction,
                  "worst_distance": fit.before.worst_distance}
            if goal is not None:
                _warn_goal_moved(target_path.positions[-1], goal, report, unkept)
        in_file = recording.notes.get("frames")
        report.update({"frames": len(target_path),
                       # a Kinect clip with gaps in its stamps is resampled at an even rate
                       "source_frames": int(in_file) if isinstance(in_file, (int, np.integer))
                       else len(recording.path),
                       "reachable_fraction": float(ik["reachable_fraction"]),
                       "worst_distance": float(ik["worst_distance"]),
                       "largest_joint_step": float(ik["max_joint_step"]),
                       "largest_step": largest_step(joints),
                       # the pose policies: how far the tool turned from the orientation asked
                       "max_orientation_error": ik.get("max_orientation_error"),
                       "straightened": ik.get("straightened"),
                       # a program sent back to its own arm: how closely its joints are kept
                       "posture_max_deviation": ik.get("posture_max_deviation")})
        progress = self._fraction_progress(f"retiming for {dst_platform.name}")
        trajectory, timing = retime_for(dst_platform, joints, speed_scale, progress=progress)
        if progress is not None:
            progress(1.0)
        report.update(timing)
        report["time_scale"] = trajectory.duration / max(target_path.duration, 1e-9)
        if cell is not None:  # what leaves the cell is never written
            from stx.core.cell import check_program

            check_program(dst_platform, trajectory.positions, cell, "trajectory sample")
            if getattr(controller, "checks_cell", False):  # on the program's own points too
                write_options = {**write_options, "cell": cell}
        to_target = PathDistance(target_path.positions)
        check_excursion(to_target(dst_platform.tool_positions(trajectory.positions)),
                        trajectory.t, max_excursion, joints, orientation)
        outputs = [Path(p) for p in controller.write(trajectory, output, **write_options)]
        written = _read_back(controller, outputs)
        deviation, away, away_t = written_deviation(dst_platform, written.positions,
                                                    target_path, written.t, to_target)
        try:  # the program's joint moves between its points, as the controller makes them
            check_excursion(away, away_t, max_excursion, joints, orientation)
        except LimitError:
            _remove(outputs)
            raise
        if cell is not None:
            report["cell"] = _written_in_cell(dst_platform, written.positions, cell,
                                              outputs).to_dict()
        farthest = int(np.argmax(away))
        report.update({"max_deviation": float(max(deviation.max(), away[farthest])),
                       "rms_deviation": float(np.sqrt(np.mean(deviation ** 2))),
                       "excursion": {"max": float(away[farthest]),
                                     "t": float(away_t[farthest])},
                       "transform": source2target.to_dict(),
                       "outputs": [str(p) for p in outputs]})
        if upload:
            try:
                report["uploaded"] = upload_outputs(outputs, upload)
            except StxError as exc:  # the program is good: say where it is
                names = ", ".join(str(o) for o in outputs)
                raise type(exc)(f"{exc}; the program is written ({names}), not sent") from None
        return TransferResult(report, outputs, target_path, trajectory, source2target, dst_platform,
                              deviation)


def check_source_program(recording: Recording, platform) -> None:
    """Refuse a robot program as a source when its robot could not run it.

    A program whose joints leave ``platform``'s position limits is a broken
    file, not a motion: InputError naming the file, the first sample (0-based,
    with its time) and joint beyond its range, and how to see them all.
    """
    limits = platform.limits
    q = recording.joints.positions
    bad = limits.outside(q)
    if not bad.any():
        return
    i, j = (int(v) for v in np.argwhere(bad)[0])
    count = int(bad.any(axis=1).sum())
    raise InputError(
        f"sample {i} (t = {recording.joints.t[i]:.3f} s) puts joint "
        f"{limits.joint_names[j]!r} at {q[i, j]:.6g} rad, outside its range "
        f"[{limits.lower[j]:.6g}, {limits.upper[j]:.6g}] rad ({count} of {len(q)} samples are "
        f"outside); {platform.name} could not run this program (stx verify lists them)",
        source=recording.source)


def upload_outputs(outputs, url: str):
    """Send the program files ``outputs`` to ``ftp://HOST/PATH`` (what ``--upload`` does)."""
    from stx.adapters.motoman.upload import upload_jobs

    return upload_jobs(outputs, url)


def retime_for(platform, joints, speed_scale: float = 1.0, pace: bool = True, progress=None):
    """The IK's joint path retimed within ``platform``'s limits (scaled by
    ``speed_scale``), sampled at its controller rate: (JointTrajectory, notes).
    With ``pace`` the motion follows the frames' own timing where the limits
    allow (see :mod:`stx.core.retiming.demonstration`: the frames thinned first);
    a long speed-scaled motion is the full-speed one slowed down
    (:func:`stx.core.retiming.retime_scaled`, beyond its SLOWED_BEYOND);
    ``progress(fraction)`` is told how far along the path the retimer is."""
    from stx.core.retiming.demonstration import retime_demonstration

    retimed, notes = retime_demonstration(joints, platform.limits, pace=pace, progress=progress,
                                          speed_scale=speed_scale)
    trajectory = retimed.to_trajectory(platform.controller_rate)
    stop_times = retimed.stop_times
    return trajectory, {"duration": float(retimed.duration), "waypoints": notes["waypoints"],
                        "stops": len(stop_times), "stop_times": stop_times,
                        "stopped_pieces": retimed.stopped_pieces,
                        "retime_max_deviation": float(retimed.max_deviation)}


#: The fit is said to have moved the skill's end off its goal beyond this (m).
GOAL_MOVED = 1e-3


def _warn_goal_moved(end, goal, report: dict, reason: str | None = None) -> None:
    """Report (``goal_miss``, m) and warn how far a fit moved the path's end (3,) from
    the goal (3,) metres, and why it could not keep it (``reason``, from
    :func:`stx.plugins.fit.goal_unkept`)."""
    import warnings

    miss = float(np.linalg.norm(np.asarray(end) - np.asarray(goal, dtype=float)))
    report["goal_miss"] = miss
    if miss > GOAL_MOVED:
        why = f": {reason}" if reason else ""
        warnings.warn(f"--fit-workspace scaled and shifted the path after its end was moved "
                      f"to the goal, so it now ends {1000 * miss:.0f} mm from it{why}; give a "
                      f"goal the arm reaches the path at, or leave the fit out", stacklevel=3)


def _read_back(controller, outputs):
    """The JointTrajectory of the program ``outputs`` as ``controller`` reads it;
    a program that does not read back is removed again (its InputError says so)."""
    try:
        return controller.read(outputs[0])
    except InputError as exc:
        _remove(outputs)
        raise InputError(f"the program written does not read back, so it was removed: "
                         f"{exc.reason}", exc.source, exc.line) from None


def _written_in_cell(platform, written, cell, outputs):
    """The cell's report on the program's joint moves as written (read back); a
    program that leaves the cell is removed again (LimitError). A controller that
    does not check the cell itself (``checks_cell``) could write one from samples
    that were inside."""
    from stx.core.cell import check_program

    try:
        return check_program(platform, written, cell, "program point")
    except LimitError:
        _remove(outputs)
        raise


def _remove(outputs) -> None:
    """Delete the program files ``outputs`` (paths), those that exist."""
    for path in outputs:
        path.unlink(missing_ok=True)


def written_deviation(platform, written, target_path: CartesianPath, times=None,
                      to_target=None):
    """How far the tool path of a program as written and the target path are apart,
    both ways: ``(along (n,), away (m,), when (m,))``.

    The tool path is the program's points ``written`` (k, dof; radians, read back)
    with the joints interpolated linearly between them (joint moves,
    :func:`~stx.core.deviation.dense_joint_path`), through forward kinematics.
    ``along``: metres from each target point to the tool path (how closely the
    program follows it). ``away``: metres from each of the m samples of the tool
    path to the target path, which shows where the tool leaves it (a joint that
    turns fast between two close points, a wrist flip at a stop). ``when``: the time
    (s, ``times`` (k,) of the program's points; default their indices) of the point
    each sample's move starts from. ``to_target``: the target path's
    :class:`~stx.plugins.excursion.PathDistance`, if the caller has one.
    """
    from stx.core.deviation import dense_joint_path, path_deviation

    dense, index = dense_joint_path(written)
    tool = platform.tool_positions(dense)
    when = (np.arange(len(written)) if times is None else np.asarray(times, float))[index]
    to_target = PathDistance(target_path.positions) if to_target is None else to_target
    return path_deviation(target_path.positions, tool), to_target(tool), when
