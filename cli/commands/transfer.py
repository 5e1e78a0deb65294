"""``stx transfer``: a demonstration on one platform as a program for another."""

import math

import click

from ..common import (STOPPED_PIECES, FiniteRange, MAX_TRAJECTORIES, Progress, cell_option,
                      distinct_files, echo_json, make_platform, nonempty_path, output_path,
                      parse_floats, parse_params, plot_path, refuse_unused, registry)


#: The summary says where the tool leaves the path by this much (m) or more.
EXCURSION_NOTED = 0.005


def default_output(clip, controller_suffix: str) -> str:
    """The program's file name from the clip's (``DEMO`` without one): a valid job name."""
    import re
    from pathlib import Path

    stem = "DEMO" if clip is None else Path(clip).stem
    name = re.sub(r"[^A-Z0-9_]", "_", stem.upper())[:8] or "SKILL"
    if not name[0].isalpha():
        name = ("S" + name)[:8]
    suffix = controller_suffix.upper() if controller_suffix == ".jbi" else controller_suffix
    return name + suffix


@click.command(name="transfer")
@click.argument("clips", nargs=-1, type=click.Path(exists=True, dir_okay=False))
@click.option("--from", "source", default=None,
              help="Platform the demonstration is of (default: human; a skill file's own).")
@click.option("--from-param", "source_params", multiple=True, metavar="KEY=VALUE",
              help="A parameter of the source platform (repeatable), e.g. --from-param "
                   "tool_length=0.12 for the tool an HP3JC job was written for.")
@click.option("--to", "target", required=True, help="Platform to write a program for.")
@click.option("--to-param", "target_params", multiple=True, metavar="KEY=VALUE",
              help="A parameter of the target platform (repeatable), e.g. --to-param "
                   "tool_length=0.12 for the HP3JC's tool; stx verify takes it as -p.")
@click.option("-o", "--output", type=click.Path(), callback=output_path,
              help="Program file; its suffix picks the format (default from the clip's name). "
                   "With several clips, a folder.")
@click.option("--asf", type=click.Path(exists=True, dir_okay=False),
              help="Skeleton of a motion-capture clip (default: the subject's ASF beside it).")
@click.option("--fps", type=FiniteRange(1, 10_000),
              help="Frame rate of the clip, Hz (AMC: 120 Hz).")
@click.option("--raw", is_flag=True, help="Do not low-pass filter the source.")
@click.option("--direct", is_flag=True, help="Skip the dictionary and DMPs (direct transfer).")
@click.option("--goal", help="New end point X,Y,Z of the skill, metres in the target's base frame.")
@click.option("--via", multiple=True, help="Platform the chain must pass through (repeatable).")
@click.option("--orientation", type=click.Choice(["source", "fixed", "free"]),
              help="Tool orientation: the source's (default when it has one), one fixed "
                   "orientation, or free (kept away from joint limits).")
@click.option("--fit-workspace", is_flag=True,
              help="Scale and shift the path until the arm reaches all of it (inside the cell).")
@cell_option
@click.option("--nnz", type=click.IntRange(min=1), help="Non-zero codes per window.")
@click.option("--tol", "tol_mm", type=FiniteRange(0, 1000, min_open=True),
              help="Coding error tolerance, millimetres.")
@click.option("--max-excursion", "max_excursion_mm",
              type=FiniteRange(min=0, min_open=True, infinity=True),
              default=100.0, show_default=True, metavar="MM",
              help="Refuse a program whose tool would leave the path by more than MM "
                   "millimetres (a posture change or a fast joint turn swings it off); "
                   "inf allows any.")
@click.option("--speed-scale", type=FiniteRange(0.01, 1), default=1.0,  # MIN_SPEED_SCALE
              show_default=True, help="Scale the robot's speed limits down (at 0.01 the motion "
                                      "takes 100 times as long).")
@click.option("--dictionary", "dictionary_file", type=click.Path(exists=True, dir_okay=False),
              help="Code with this dictionary file of the source platform (a library's "
                   "dictionary.npz; default the store's, learned on first use).")
@click.option("--trajectories", type=click.IntRange(10, MAX_TRAJECTORIES), default=10000,
              show_default=True,
              help="Potential trajectories a dictionary learned on first use is taught with.")
@click.option("--bases", type=click.IntRange(1, 255), default=25, show_default=True,
              help="Bases of a dictionary learned on first use.")
@click.option("--store", type=click.Path(file_okay=False), callback=nonempty_path,
              help="Cache of registrations and dictionaries (default $STX_HOME).")
@click.option("--upload", callback=nonempty_path, help="Send the program to ftp://HOST/PATH.")
@click.option("--jobs", type=click.IntRange(1, 256), default=1, show_default=True,
              help="Clips transferred at once, each in its own process (with several clips).")
@click.option("--json", "as_json", is_flag=True, help="One JSON object on stdout.")
@click.option("--plot", type=click.Path(dir_okay=False), callback=plot_path,
              help="Draw the paths to FILE.png.")
def command(clips, source, source_params, target, target_params, output, asf, fps, raw,
            direct, goal, via, orientation, fit_workspace, cell, nnz, tol_mm, max_excursion_mm,
            speed_scale, dictionary_file, trajectories, bases, store, upload, jobs, as_json, plot):
    """Transfer CLIP (or the built-in demonstration) from one platform to another.

    CLIP is a recording (motion capture, Kinect skeletons, a path CSV), a
    robot program, or a skill file (.stx) whose codes are decoded as they are.

    The demonstration is coded on the source's motion dictionary, decoded
    with DMPs, mapped through the chain of registrations into the target's
    base frame, solved by IK, retimed within the target's joint limits and
    written as the target's program (INFORM jobs for motoman, a
    joint_recorder CSV or ROS trajectory JSON for baxter, a trajectory CSV or
    ROS JSON for a plugin's robot with no controller of its own). Dictionaries and
    registrations are computed on first use and cached. Several clips are
    transferred one after the other, each program in its own folder under
    -o (default: here), named after the clip; --jobs N transfers up to N at
    once.

        stx transfer --from human --to motoman

        stx transfer 13_17.amc --to motoman -o BOXING.JBI --via baxter

        stx transfer --to motoman --cell 'z>=0.05' --fit-workspace

        stx transfer clips/*.amc --to motoman --orientation free --jobs 4

        stx transfer lib/wash.stx --to baxter --goal 0.7,-0.3,0.2
    """
    if nnz is not None and tol_mm is not None:
        raise click.UsageError("give either --nnz or --tol, not both")
    context = click.get_current_context()
    if direct:
        refuse_unused(context, ("nnz", "tol_mm", "dictionary_file", "trajectories", "bases"),
                      "with --direct (it skips the dictionary)")
    if dictionary_file is not None:
        refuse_unused(context, ("trajectories", "bases"),
                      "with --dictionary (the file's dictionary is used as it is)")
    from stx.plugins.transfer import Transfer, is_skill_file

    progress = Progress()
    transfer = Transfer(registry(), store=store, progress=progress,
                        dictionary_params={"n_trajectories": trajectories, "n_bases": bases})
    raw_target = target
    target_name = transfer.registry.platform_info(target).name
    if target_params:  # the target as parametrized: its own registration, IK and limits
        target = make_platform(target, target_params, hint="--to-param")
    else:
        target = target_name
    goal_point = None if goal is None else parse_floats([goal], 3, "--goal", "--goal")
    options = dict(direct=direct, goal=goal_point, via=via, orientation=orientation,
                   fit_workspace=fit_workspace, nnz=nnz, tol_mm=tol_mm, speed_scale=speed_scale,
                   upload=upload, cell=cell,
                   max_excursion=None if max_excursion_mm == float("inf")
                   else max_excursion_mm / 1000.0)
    if dictionary_file is not None:
        options["dictionary"] = given_dictionary(transfer, dictionary_file, clips, source)
    read_options = dict(asf=asf, fps=fps, raw=raw, dictionary=options.get("dictionary"))
    if clips and all(is_skill_file(clip) for clip in clips):
        refuse_unused(context, ("trajectories", "bases"),
                      "with a skill file (the dictionary it was coded with decodes it)")
    model_name = None
    if source_params:  # the source as parametrized: the model its recording is read with
        if asf is not None and any(p.startswith("asf=") for p in source_params):
            raise click.UsageError("give --asf or --from-param asf=..., not both")
        own = transfer.platform_of(clips[0]) if clips and source is None else None
        model_name = source or own or "human"
        read_options["model"] = make_platform(model_name, source_params, hint="--from-param")
    if len(clips) > 1:
        if plot:
            raise click.UsageError("--plot draws one transfer; give one clip")
        from stx.core.dictionary.store import default_store
        from stx.plugins.batch import BatchSettings

        from ._transfer_batch import transfer_batch

        settings = BatchSettings(
            target=raw_target, target_params=parse_params(target_params, "--to-param"),
            source=source, model=model_name,
            model_params=parse_params(source_params, "--from-param"),
            read_options={k: v for k, v in read_options.items() if k != "model"},
            options=options, store=str(transfer.store or default_store()),
            dictionary_params=transfer.dictionary_params)
        code = transfer_batch(transfer, clips, settings, output, progress, as_json, jobs)
        raise click.exceptions.Exit(code)
    clip = clips[0] if clips else None
    distinct_files(CLIP=clip, **{"-o": output, "--plot": plot})
    recording = transfer.load(clip, source, **read_options)
    if output is None:
        output = default_output(clip, transfer.registry.controller(target_name).formats[0])
    result = transfer.run(recording, target, output, **options)
    progress.close()
    report = result.report
    if plot:
        from stx.plugins.transfer_plot import plot_transfer

        plot_transfer(recording, result, plot)
        report["plot"] = plot
    if as_json:
        echo_json(report)
        return
    echo_summary(report)


def given_dictionary(transfer, dictionary_file, clips, source):
    """The MotionDictionary of ``--dictionary``; one of another platform than the
    recordings' (``source``, default human; skill files are checked by id) fails now,
    naming the file."""
    from stx.core.dictionary.model import MotionDictionary
    from stx.core.errors import InputError
    from stx.plugins.transfer import is_skill_file

    dictionary = MotionDictionary.load(dictionary_file)
    recordings = not clips or not all(is_skill_file(c) for c in clips)
    expected = transfer.registry.platform_info(source or "human").name
    if recordings and dictionary.platform and dictionary.platform != expected:
        raise InputError(f"dictionary {dictionary.id} is for platform {dictionary.platform!r}, "
                         f"not the source's {expected!r}", source=dictionary_file)
    return dictionary


def echo_summary(report) -> None:
    """The text summary of one transfer's report."""
    click.echo(f"{report['source'] or 'demonstration'}: {report['from']} -> {report['to']} via "
               f"{' -> '.join(report['path'])} ({report['method']}, orientation "
               f"{report['orientation']})")
    # after --fit-workspace the job reaches every frame; the figures are the registered path's
    registered = " as registered" if "fit_workspace" in report else ""
    inside = " inside the cell" if "cell" in report else ""
    in_file = report.get("source_frames", report["frames"])
    resampled = f" ({in_file} in the file, resampled)" if in_file != report["frames"] else ""
    click.echo(f"  frames {report['frames']}{resampled}, reachable{inside}{registered} "
               f"{100 * report['reachable_fraction']:.1f} % (worst "
               f"{1000 * report['worst_distance']:.1f} mm outside)")
    if "fit_workspace" in report:
        click.echo(f"  {report['fit_workspace'].get('message', '')}")
    if "cell" in report:
        cell = report["cell"]
        click.echo(f"  inside the cell ({cell['bounds']}) at all "
                   f"{cell['frames']} samples of the program's joint moves")
    if report.get("straightened"):
        click.echo(f"  wrist near straight at {report['straightened']} frames: R held there, the "
                   f"tool turned up to {math.degrees(report['max_orientation_error']):.2f} deg "
                   "from the orientation asked, the tool point kept")
    if report.get("posture_max_deviation") is not None:
        click.echo(f"  the program's own posture followed: every joint within "
                   f"{math.degrees(report['posture_max_deviation']):.2f} deg of it")
    click.echo(f"  duration {report['duration']:.2f} s, time scale {report['time_scale']:.2f}")
    if report.get("stops"):
        times = report["stop_times"]
        when = ", ".join(f"{t:.2f}" for t in times[:5]) + (", ..." if len(times) > 5 else "")
        click.echo(f"  comes to rest at {report['stops']} waypoints on the way (t = {when} s; "
                   "where its spline would leave a joint's range or bend too tightly)")
    if report.get("stopped_pieces"):
        click.echo(f"  {STOPPED_PIECES.format(n=report['stopped_pieces'])}")
    click.echo(f"  path deviation max {1000 * report['max_deviation']:.2f} mm, "
               f"rms {1000 * report['rms_deviation']:.2f} mm")
    from stx.plugins.excursion import posture_change

    posture = posture_change(report.get("largest_step"))
    if posture:
        click.echo(f"  the arm changes posture: {posture}")
    excursion = report.get("excursion")
    if excursion and excursion["max"] >= EXCURSION_NOTED:
        click.echo(f"  the tool leaves the path by up to {1000 * excursion['max']:.0f} mm "
                   f"(t = {excursion['t']:.2f} s: a joint turning fast between two close "
                   "points, or the arm changing posture at a stop)")
    for out in report["outputs"]:
        click.echo(f"  wrote {out}")
