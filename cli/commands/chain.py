"""``stx chain``: the composed similarity between two platforms along registrations."""

import click

from ..common import echo_json, nonempty_path, registry
from ._registration import progress_bar, transform_lines


@click.command(name="chain")
@click.option("--from", "source", required=True, metavar="PLATFORM", help="Source platform.")
@click.option("--to", "target", required=True, metavar="PLATFORM", help="Target platform.")
@click.option("--via", multiple=True, metavar="PLATFORM",
              help="Pass through this platform (repeatable, in order).")
@click.option("--store", type=click.Path(file_okay=False), callback=nonempty_path,
              help="stx home holding cached registrations (default $STX_HOME or ~/.cache/stx).")
@click.option("--no-average", is_flag=True,
              help="Do not make loops of registrations consistent (Sim(3) averaging).")
@click.option("--json", "as_json", is_flag=True, help="One JSON object on stdout.")
def command(source, target, via, store, no_average, as_json):
    """Path of registrations from --from to --to, each edge, and the composed transform.

    The chain follows the registrations (declared pairs, and any made with
    stx register) of least accumulated relative residual; missing
    registrations are computed and cached first. rms is the accumulated
    residual in metres of the target frame; inlier_fraction the weakest edge's.
    """
    from stx.plugins.chains import transform_between

    with progress_bar(f"registering for {source} -> {target}") as progress:
        _, report = transform_between(registry(), source, target, store=store, via=via,
                                      progress=progress, average=not no_average)
    out = report.to_dict()
    if as_json:
        echo_json(out)
        return
    click.echo("path: " + " -> ".join(out["path"]))
    for edge in out["edges"]:
        click.echo(f"{edge['source']} -> {edge['target']} ({edge['origin']}): "
                   f"rms {edge['rms']:.6f} m, relative {edge['relative_rms']:.4f}, "
                   f"inliers {100 * edge['inlier_fraction']:.1f} %")
        for line in transform_lines(edge):
            click.echo(line)
    click.echo(f"composed {out['path'][0]} -> {out['path'][-1]}: rms {out['rms']:.6f} m "
               f"(accumulated), relative {out['relative_rms']:.4f}")
    for line in transform_lines(out):
        click.echo(line)
    for loop in out["loops"]:
        before, after = loop["before"], loop["after"]
        click.echo("loop " + " -> ".join(loop["loop"]) + ": inconsistency "
                   f"{before['rotation_deg']:.3f} deg, scale {before['scale']:.2e}, "
                   f"{before['translation']:.4f} m before averaging; "
                   f"{after['rotation_deg']:.3f} deg, scale {after['scale']:.2e}, "
                   f"{after['translation']:.4f} m after")
