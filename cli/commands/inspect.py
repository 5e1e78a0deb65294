"""``stx inspect``: what a motion clip holds (frames, rate, arm bones, glitches, hand range)."""

import click

from ..common import FiniteRange, echo_json, plot_path


@click.command(name="inspect")
@click.argument("clip", type=click.Path(exists=True, dir_okay=False))
@click.option("--asf", type=click.Path(exists=True, dir_okay=False),
              help="Skeleton (ASF) of the clip's subject; default: SUBJECT.asf beside an AMC "
                   "clip, else stx's built-in generic adult arm.")
@click.option("--fps", type=FiniteRange(1, 10_000),
              help="Frame rate, Hz (default 120 for AMC, 30 for Kinect).")
@click.option("--raw", is_flag=True, help="No low-pass filter (glitches are still repaired).")
@click.option("--format", "format_", metavar="NAME",
              help="Force a reader (amc, msrc12, msr-action3d, msr-daily3d, utkinect).")
@click.option("--plot", type=click.Path(dir_okay=False), callback=plot_path, metavar="FILE.png",
              help="Draw the hand's 3D path into FILE.png.")
@click.option("--json", "as_json", is_flag=True, help="One JSON object on stdout.")
def command(clip, asf, fps, raw, format_, plot, as_json):
    """Frames, frame rate, duration, arm bones, glitches repaired and the hand's range of
    motion (metres, human frame: origin at the clavicle, y up, z forward) of CLIP."""
    from ..sources import plot_path, read_clip, summary

    recording = read_clip(clip, asf=asf, fps=fps, raw=raw, format=format_)
    info = summary(recording)
    if plot:
        plot_path(recording, plot)
    if as_json:
        echo_json(info)
        return
    notes = info["notes"]
    rate = f"{info['fps']:g} Hz" + (" (assumed)" if notes.get("fps_assumed") else "")
    click.echo(f"{clip}: {info['format']}, {info['frames']} frames at {rate}, "
               f"{info['duration']:.3f} s")
    if info["bones"]:
        click.echo(f"  arm: {' '.join(info['bones'])}  (skeleton: {notes.get('asf')}"
                   + (f", {notes['asf_source']}" if notes.get("asf_source") else "") + ")")
    else:  # a hand path CSV: no joints
        asf = notes.get("platform_parameters", {}).get("asf")
        click.echo(f"  arm: a hand path, no joints (registered as {asf or 'the built-in adult'})")
    spans = notes.get("glitch_frames") or notes.get("glitch_samples") or []
    where = ", ".join(f"{a}-{b}" for a, b in spans)
    click.echo(f"  glitches repaired: {info['glitches_repaired']}" + (f" ({where})" if where else ""))
    click.echo("  filter: " + (f"zero-phase low-pass {notes['cutoff_hz']:g} Hz"
                               if notes.get("filtered") else
                               "none (--raw)" if "filtered" in notes else "none (read as written)"))
    hand = info["hand_range"]
    for k, axis in enumerate("xyz"):
        click.echo(f"  hand {axis}: {hand['min'][k]:+.3f} .. {hand['max'][k]:+.3f} m "
                   f"(span {hand['span'][k]:.3f})")
