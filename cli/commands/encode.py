"""``stx encode``: code a demonstration as a skill file on its platform's dictionary."""

import click

from ..common import (FiniteRange, distinct_files, echo_json, make_platform, output_path,
                      param_option, plot_path, refuse_unused)
from ._dictionary_options import learning_options, obtain_dictionary, store_option


def read_path(clip, platform, asf, raw):
    """``(path, parameters)`` of CLIP: a ``t,x,y,z`` CSV, else the clip as ``stx export``
    reads it, and the keyword arguments of the platform model it was measured with."""
    from stx.core.dictionary.pathcsv import looks_like_path_csv, read_path_csv
    from stx.core.errors import InputError

    with open(clip, "rb") as handle:
        head = handle.read(4096)
    if asf is not None and platform.name != "human":
        raise click.BadParameter(f"a skeleton is a human arm's; platform {platform.name!r} "
                                 "has none", param_hint="--asf")
    if looks_like_path_csv(head):
        parameters = dict(platform.parameters)
        if asf is not None:  # whose arm the path was measured on
            parameters["asf"] = asf
        return read_path_csv(clip, frame=platform.name), parameters
    if platform.name != "human":
        raise InputError(f"only CSV t,x,y,z paths can be encoded for platform "
                         f"{platform.name!r}", source=clip)
    from ..sources import read_clip

    recording = read_clip(clip, asf=asf, raw=raw)
    return recording.path, dict(recording.notes.get("platform_parameters", {}))


def recorded_parameters(platform_name: str, parameters: dict) -> dict:
    """The model parameters a skill records: those that differ from the platform's
    defaults, files as absolute paths (so that the skill can be transferred from
    another folder)."""
    import os

    from ..common import registry

    defaults = registry().platform(platform_name).parameters
    kept = {}
    for key, value in parameters.items():
        if value == defaults.get(key):
            continue
        if isinstance(value, str) and os.path.isfile(value):
            value = os.path.abspath(value)
        kept[key] = value
    return kept


@click.command(name="encode")
@click.argument("clip", type=click.Path(exists=True, dir_okay=False))
@click.option("--from", "source", required=True, help="Platform the clip belongs to.")
@click.option("-o", "--output", required=True, type=click.Path(dir_okay=False),
              callback=output_path,
              help="Skill file to write (.stx).")
@click.option("--asf", type=click.Path(exists=True, dir_okay=False), default=None,
              help="Skeleton file for motion capture clips.")
@click.option("--nnz", type=click.IntRange(1), default=None,
              help="At most K non-zero weights per window.")
@click.option("--tol", type=FiniteRange(0, 1000, min_open=True), default=None,
              help="Largest RMS error per window, mm (default 1 mm).")
@click.option("--raw", is_flag=True, help="Code the unfiltered path.")
@click.option("--window", type=FiniteRange(0.01, 3600), default=None,
              help="Window duration, s (default: with --tol the one among 0.2-0.5 s "
                   "that meets it in the fewest bytes; with --nnz 0.3).")
@click.option("--overlap", type=FiniteRange(0, 3600), default=0.0, show_default=True,
              help="Seconds shared by consecutive windows.")
@click.option("--dictionary", "dictionary_file", type=click.Path(exists=True, dir_okay=False),
              default=None, help="Use this dictionary file instead of the store's.")
@learning_options
@store_option
@click.option("--json", "as_json", is_flag=True, help="One JSON object on stdout.")
@click.option("--plot", type=click.Path(dir_okay=False), callback=plot_path, default=None,
              help="Draw original against reconstruction and the error distribution.")
@param_option
def command(clip, source, output, asf, nnz, tol, raw, window, overlap, dictionary_file,
            trajectories, bases, seed, store, as_json, plot, params):
    """Code CLIP (a demonstration of platform --from) as sparse weights in SKILL.stx.

    The path is cut into windows, each coded by the Lasso on the platform's
    dictionary (learned first if it is not stored). Budget: --nnz K weights
    per window, or --tol MM of RMS error per window.
    """
    distinct_files(CLIP=clip, **{"-o": output, "--plot": plot})
    import dataclasses
    import os

    from stx.core.dictionary.model import MotionDictionary
    from stx.core.dictionary.skill import DEFAULT_TOLERANCE, decode_skill, encode_path
    from stx.core.dictionary.skillfile import write_skill
    from stx.core.errors import InputError

    if nnz is not None and tol is not None:
        raise click.UsageError("give --nnz or --tol, not both")
    if dictionary_file is not None:
        refuse_unused(click.get_current_context(), ("trajectories", "bases", "seed", "store"),
                      "with --dictionary (the file's dictionary is used as it is)")
    from stx.core.dictionary.skill import DEFAULT_WINDOW

    coded_with = window if window is not None or nnz is None else DEFAULT_WINDOW
    if coded_with is not None and overlap >= coded_with:  # before the dictionary is learned
        default = "" if window is not None else " --nnz codes with"
        raise click.BadParameter(f"{overlap:g} s is not shorter than the window{default} "
                                 f"({coded_with:g} s)", param_hint="--overlap")
    plat = make_platform(source, params)
    path, measured_with = read_path(clip, plat, asf, raw)
    if window is not None and window > path.duration:
        # past its end a path is continued at its final velocity for a window to follow:
        # a window mostly past the end codes that continuation (3600 s on 13_17: 6.9 m RMS)
        raise click.BadParameter(f"{window:g} s is longer than the clip ({path.duration:.3g} s)",
                                 param_hint="--window")
    if dictionary_file is not None:
        dictionary = MotionDictionary.load(dictionary_file)
        if dictionary.platform and dictionary.platform != plat.name:
            raise InputError(f"dictionary {dictionary.id} is for platform "
                             f"{dictionary.platform!r}, not {plat.name!r}", source=dictionary_file)
    else:
        dictionary, _, _ = obtain_dictionary(plat, store, trajectories, bases, seed,
                                             quiet=as_json)
    skill = encode_path(path, dictionary, nnz=nnz, tol=None if tol is None else tol / 1000,
                        window=window, overlap=overlap, platform=plat.name)
    skill = dataclasses.replace(skill, platform_parameters=recorded_parameters(plat.name,
                                                                               measured_with))
    write_skill(skill, output)
    stats = skill.stats
    target = (DEFAULT_TOLERANCE if nnz is None else None) if tol is None else tol / 1000
    if target is not None and stats["rmse"] > target:
        click.echo(f"Warning: the reconstruction's RMS {1000 * stats['rmse']:.3f} mm is above "
                   f"the {1000 * target:g} mm tolerance: {dictionary.n_bases} bases cannot code "
                   f"this path that closely (a shorter --window or more --bases may)", err=True)
    file_bytes = os.path.getsize(output)
    out = {"clip": clip, "skill": output, "platform": plat.name, "dictionary_id": dictionary.id,
           "frames": len(path), "duration": path.duration, "windows": skill.n_windows,
           "tolerance": target,
           "tolerance_met": None if target is None else bool(stats["rmse"] <= target),
           "nnz": skill.nnz, "rmse": stats["rmse"], "max_error": stats["max_error"],
           "bytes": file_bytes, "payload_bytes": skill.payload_bytes,
           "raw_float32_bytes": stats["raw_float32_bytes"],
           "compression": stats["raw_float32_bytes"] / skill.payload_bytes}
    if plot:
        from stx.core.dictionary.plots import plot_reconstruction

        budget = (f"at most {nnz} weight{'' if nnz == 1 else 's'} per window" if target is None
                  else f"tolerance {1000 * target:g} mm RMS per window")
        spec = skill.window
        overlap_text = f", {spec.overlap:g} s overlap" if spec.overlap else ""
        plot_reconstruction(path, decode_skill(skill, dictionary), plot,
                            title=f"{os.path.basename(clip)} on {plat.name}: {budget}, "
                                  f"{spec.duration:g} s windows{overlap_text}; {skill.nnz} "
                                  f"weights in {skill.n_windows} windows; dictionary "
                                  f"{dictionary.id}",
                            window_starts=spec.starts(skill.t0, skill.duration),
                            window_duration=spec.duration, tolerance_m=target)
        out["plot"] = plot
    if as_json:
        echo_json(out)
        return
    click.echo(f"{output}: {len(path)} frames ({path.duration:.2f} s) as {skill.nnz} weights in "
               f"{skill.n_windows} windows, {skill.payload_bytes} bytes "
               f"({_ratio(out['compression'])} than float32), file {file_bytes} bytes")
    click.echo(f"  reconstruction RMS {1000 * stats['rmse']:.3f} mm, max "
               f"{1000 * stats['max_error']:.3f} mm (dictionary {dictionary.id})")


def _ratio(compression: float) -> str:
    """'10.5x smaller', or for a path too short to gain from coding '2.5x larger'."""
    if compression >= 1:
        return f"{compression:.1f}x smaller"
    return f"{1 / compression:.1f}x larger"
