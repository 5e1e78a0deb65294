"""``stx export``: a motion clip's right-arm path as CSV (t, x, y, z)."""

import click

from ..common import FiniteRange, distinct_files, output_path, plot_path


@click.command(name="export")
@click.argument("clip", type=click.Path(exists=True, dir_okay=False))
@click.option("-o", "--output", required=True, type=click.Path(dir_okay=False),
              callback=output_path,
              metavar="PATH.csv", help="CSV file to write.")
@click.option("--asf", type=click.Path(exists=True, dir_okay=False),
              help="Skeleton (ASF) of the clip's subject; default: SUBJECT.asf beside an AMC "
                   "clip, else stx's built-in generic adult arm.")
@click.option("--fps", type=FiniteRange(1, 10_000),
              help="Frame rate, Hz (default 120 for AMC, 30 for Kinect).")
@click.option("--raw", is_flag=True, help="No low-pass filter (glitches are still repaired).")
@click.option("--all-joints", is_flag=True, help="Also write elbow and wrist columns.")
@click.option("--format", "format_", metavar="NAME",
              help="Force a reader (amc, msrc12, msr-action3d, msr-daily3d, utkinect).")
@click.option("--plot", type=click.Path(dir_okay=False), callback=plot_path, metavar="FILE.png",
              help="Draw the hand's 3D path into FILE.png.")
def command(clip, output, asf, fps, raw, all_joints, format_, plot):
    """Write CLIP's hand path to PATH.csv: header t,x,y,z; seconds and metres in the human
    frame (origin at the start of the right clavicle, y up, x to the subject's left,
    z forward). With --all-joints also elbow_x..wrist_z."""
    distinct_files(CLIP=clip, **{"-o": output, "--plot": plot})
    from ..sources import plot_path, read_clip
    from stx.core.atomic import atomic_writer
    from stx.core.dictionary.pathcsv import MIN_SAMPLES
    from stx.core.errors import InputError

    recording = read_clip(clip, asf=asf, fps=fps, raw=raw, format=format_)
    path = recording.path
    if len(path) < MIN_SAMPLES:  # a file no reader of paths would take
        raise InputError(f"the clip has {len(path)} frame; a path file needs at least "
                         f"{MIN_SAMPLES} (nothing written)", source=clip)
    columns = [path.t[:, None], path.positions]
    header = ["t", "x", "y", "z"]
    if all_joints:
        missing = [name for name in ("elbow", "wrist") if name not in path.landmarks]
        if missing:
            raise InputError(f"--all-joints: the recording has no {' or '.join(missing)} "
                             "points, only the hand's path", source=clip)
        for name in ("elbow", "wrist"):
            columns.append(path.landmarks[name])
            header += [f"{name}_{a}" for a in "xyz"]
    import numpy as np

    table = np.hstack(columns)
    with atomic_writer(output, "w", newline="\n") as handle:
        handle.write(",".join(header) + "\n")
        for row in table:
            handle.write(",".join(f"{v:.6f}" for v in row) + "\n")
    if plot:
        plot_path(recording, plot)
    click.echo(f"{output}: {len(table)} rows, {path.duration:.3f} s"
               + (f", {recording.notes['glitches_repaired']} glitches repaired"
                  if recording.notes.get("glitches_repaired") else ""), err=True)
