"""``stx decode``: rebuild a skill's path from its dictionary's DMPs."""

import click

from ..common import FiniteRange, distinct_files, echo_json, output_path, plot_path
from ._dictionary_options import parse_point, store_option


@click.command(name="decode")
@click.argument("skill_file", metavar="SKILL", type=click.Path(exists=True, dir_okay=False))
@click.option("-o", "--output", required=True, type=click.Path(dir_okay=False),
              callback=output_path,
              help="CSV file to write (t,x,y,z; s, m).")
@click.option("--goal", default=None, metavar="X,Y,Z", help="New goal, metres.")
@click.option("--start", default=None, metavar="X,Y,Z", help="New start, metres.")
@click.option("--time-scale", type=FiniteRange(1e-3, 1e3), default=1.0,
              show_default=True, help="Duration multiplier (2 = half speed).")
@click.option("--rate", type=FiniteRange(1, 10_000), default=None,
              help="Output rate, Hz (default: the original time stamps).")
@click.option("--dictionary", "dictionary_file", type=click.Path(exists=True, dir_okay=False),
              default=None, help="Dictionary file (default: found by id in the skill's folder "
                                 "or the store).")
@store_option
@click.option("--json", "as_json", is_flag=True, help="One JSON object on stdout.")
@click.option("--plot", type=click.Path(dir_okay=False), callback=plot_path, default=None,
              help="Draw the decoded path and, with --goal/--start, the moved one.")
def command(skill_file, output, goal, start, time_scale, rate, dictionary_file, store, as_json,
            plot):
    """Decode SKILL into a path CSV (t,x,y,z) in the source platform's frame.

    The path is the weighted combination of the bases' DMP rollouts;
    --time-scale stretches it in time. --goal and --start move it: a reach
    (a motion that ends well away from its start) is turned and scaled onto
    the new start and goal, its shape kept; a motion that ends near its start
    (wiping) is moved to the new start and the rest of the goal's offset is
    blended in over its duration, its size kept. Without --rate the rows are
    at the clip's original time stamps.
    """
    distinct_files(SKILL=skill_file, **{"-o": output, "--plot": plot})
    import os

    from stx.core.dictionary.model import MotionDictionary
    from stx.core.dictionary.pathcsv import write_path_csv
    from stx.core.dictionary.skill import MAX_DECODED_ROWS, check_dictionary, decode_skill
    from stx.core.dictionary.skillfile import read_skill
    from stx.core.dictionary.store import find_dictionary
    from stx.core.errors import InputError

    goal_point = parse_point(goal, "--goal")
    start_point = parse_point(start, "--start")
    skill = read_skill(skill_file)
    try:
        if dictionary_file is not None:
            dictionary = MotionDictionary.load(dictionary_file)
        else:
            dictionary = find_dictionary(skill.dictionary_id, store,
                                         also=[os.path.dirname(os.path.abspath(skill_file))],
                                         platform=skill.platform)
        check_dictionary(skill, dictionary)
    except InputError as exc:  # a dictionary that does not fit: say which skill
        if exc.source is not None:
            raise
        raise InputError(exc.reason, source=skill_file) from None
    rows = (skill.duration * time_scale * rate + 1) if rate is not None else skill.n_samples
    if rows > MAX_DECODED_ROWS:
        raise click.BadParameter(f"{skill.duration * time_scale:.6g} s at {rate:g} Hz is "
                                 f"{rows:.3g} rows; a decoded path holds at most "
                                 f"{MAX_DECODED_ROWS:,}", param_hint="--rate")
    path = decode_skill(skill, dictionary, goal=goal_point, start=start_point,
                        time_scale=time_scale, rate=rate)
    write_path_csv(path, output)
    stats = skill.stats
    out = {"skill": skill_file, "output": output, "dictionary_id": dictionary.id,
           "platform": skill.platform, "frame": skill.frame, "rows": len(path),
           "duration": path.duration, "windows": skill.n_windows, "nnz": skill.nnz,
           "rmse": stats.get("rmse"), "max_error": stats.get("max_error"),
           "bytes": os.path.getsize(skill_file), "payload_bytes": skill.payload_bytes,
           "start": path.positions[0].tolist(), "end": path.positions[-1].tolist()}
    if plot:
        from stx.core.dictionary.plots import plot_goal_change

        moved = path if (goal_point or start_point) else None
        plain = decode_skill(skill, dictionary, time_scale=time_scale, rate=rate) \
            if moved is not None else path
        asked = [f"{name} ({', '.join(f'{v:.3f}' for v in point)}) m"
                 for name, point in (("start", start_point), ("goal", goal_point)) if point]
        title = ", ".join([os.path.basename(skill_file), *asked, f"time scale {time_scale:g}",
                           f"frame {skill.frame or skill.platform}"])
        plot_goal_change(plain, moved, plot, title=title, goal=goal_point, start=start_point)
        out["plot"] = plot
    if as_json:
        echo_json(out)
        return
    click.echo(f"{output}: {len(path)} rows over {path.duration:.3f} s in frame "
               f"{skill.frame or skill.platform!r}, from {skill.nnz} weights "
               f"(encoded RMS {1000 * (stats.get('rmse') or 0):.3f} mm)")
