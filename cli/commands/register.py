"""``stx register``: the similarity between two platforms' workspaces, or two point clouds."""

import click

from ..common import echo_json, make_platform, nonempty_path, plot_path, registry
from ._registration import progress_bar, transform_lines


@click.command(name="register")
@click.option("--from", "source", metavar="PLATFORM", help="Platform registered onto --to.")
@click.option("--to", "target", metavar="PLATFORM", help="Platform whose frame is the target.")
@click.option("--from-param", "source_params", multiple=True, metavar="KEY=VALUE",
              help="Parameter of the --from platform (repeatable), e.g. tool_length=0.1.")
@click.option("--to-param", "target_params", multiple=True, metavar="KEY=VALUE",
              help="Parameter of the --to platform (repeatable).")
@click.option("--source-cloud", type=click.Path(exists=True, dir_okay=False),
              help="Source points, N x 3 metres (.npy or .csv).")
@click.option("--target-cloud", type=click.Path(exists=True, dir_okay=False),
              help="Target points, N x 3 metres (.npy or .csv).")
@click.option("--init", "init_file", type=click.Path(exists=True, dir_okay=False),
              help="Initial guess: JSON with scale, rotation (3x3), translation (m), or matrix (4x4).")
@click.option("--init-from-standard", metavar="A,B",
              help="Initial guess from platforms A and B's matched standard motions.")
@click.option("--store", type=click.Path(file_okay=False), callback=nonempty_path,
              help="stx home holding cached registrations (default $STX_HOME or ~/.cache/stx).")
@click.option("--recompute", is_flag=True, help="Ignore a cached registration.")
@click.option("--plot", type=click.Path(dir_okay=False), callback=plot_path,
              help="Draw both clouds before and after registration to FILE.png.")
@click.option("--json", "as_json", is_flag=True, help="One JSON object on stdout.")
def command(source, target, source_params, target_params, source_cloud, target_cloud,
            init_file, init_from_standard, store, recompute, plot, as_json):
    """Find the similarity x -> s R x + t that maps one workspace onto another.

    Platforms: stx register --from motoman --to baxter. The guess from the
    platforms' matched standard motions starts Scale-ICP on their
    potential-trajectory clouds; the result is cached (keyed by both
    platforms' definitions) and used by stx chain and transfers.

    Clouds: stx register --source-cloud P.npy --target-cloud Q.npy. Without
    --init or --init-from-standard the guess aligns centroids and extents
    with the identity rotation.
    """
    platforms = source is not None or target is not None
    clouds = source_cloud is not None or target_cloud is not None
    if platforms == clouds:
        raise click.UsageError("give either --from and --to, or --source-cloud and --target-cloud")
    if platforms:
        if source is None or target is None:
            raise click.UsageError("--from and --to go together")
        if init_file or init_from_standard:
            raise click.UsageError("--init and --init-from-standard are for point clouds; "
                                   "platforms start from their standard motions")
        out, points = _platforms(source, target, source_params, target_params, store, recompute)
    else:
        if source_cloud is None or target_cloud is None:
            raise click.UsageError("--source-cloud and --target-cloud go together")
        if init_file and init_from_standard:
            raise click.UsageError("give --init or --init-from-standard, not both")
        if source_params or target_params or recompute or store:
            raise click.UsageError("--from-param, --to-param, --store and --recompute "
                                   "are for platforms")
        out, points = _clouds(source_cloud, target_cloud, init_file, init_from_standard)
    if plot:
        from stx.core.registration.plot import plot_registration
        from stx.core.sim3 import Sim3

        plot_registration(plot, points[0], points[1], Sim3.from_dict(out),
                          labels=(out["source"], out["target"]), title=_plot_title(out))
        out["plot"] = plot
    if as_json:
        echo_json(out)
        return
    origin = f" ({out['origin']})" if "origin" in out else ""
    click.echo(f"{out['source']} -> {out['target']}{origin}")
    for line in transform_lines(out):
        click.echo(line)
    click.echo(f"  rms          {out['rms']:.6f} m")
    click.echo(f"  inliers      {100 * out['inlier_fraction']:.1f} % of the source points")
    click.echo(f"  iterations   {out['iterations']}")
    if "file" in out:
        click.echo(f"  cached in    {out['file']}")


def _platforms(source, target, source_params, target_params, store, recompute):
    from stx.core.registration.platforms import workspace_cloud
    from stx.plugins.chains import as_store, register_pair

    reg = registry()
    src = make_platform(source, source_params, hint="--from-param")
    dst = make_platform(target, target_params, hint="--to-param")
    home = as_store(store)
    with progress_bar(f"registering {src.name} -> {dst.name}") as progress:
        result, origin = register_pair(reg, src, dst, store=home, progress=progress,
                                       recompute=recompute)
    out = result.to_dict()
    out.update({"origin": origin, "file": str(home.path(result.key, result.source, result.target))})
    settings = result.settings
    clouds = [workspace_cloud(p, settings["trajectories"], settings["samples"], settings["seed"])
              for p in (src, dst)]
    return out, clouds


def _clouds(source_cloud, target_cloud, init_file, init_from_standard):
    from stx.core.registration import ScaleICP
    from stx.core.registration.clouds import read_cloud

    p, q = read_cloud(source_cloud), read_cloud(target_cloud)
    init = None
    if init_file:
        init = _read_guess(init_file)
    elif init_from_standard:
        init = _standard_guess(init_from_standard)
    icp = ScaleICP().fit(p, q, init)
    out = {"source": source_cloud, "target": target_cloud}
    out.update(icp.transform_.to_dict())
    out.update({"rms": icp.rms_, "inlier_fraction": icp.inlier_fraction_,
                "target_inlier_fraction": icp.target_inlier_fraction_,
                "iterations": icp.n_iter_, "converged": icp.converged_,
                "init": icp.init_.to_dict()})
    return out, (p, q)


def _read_guess(path):
    import json

    from stx.core.errors import InputError
    from stx.core.sim3 import Sim3

    try:
        with open(path, encoding="utf-8") as handle:
            data = json.load(handle)
    except json.JSONDecodeError as exc:
        raise InputError(f"not JSON: {exc.msg}", source=path, line=exc.lineno) from None
    if not isinstance(data, dict):
        raise InputError("expected a JSON object with scale, rotation, translation", source=path)
    try:
        return Sim3.from_matrix(data["matrix"]) if "matrix" in data else Sim3.from_dict(data)
    except InputError as exc:
        raise InputError(exc.reason, source=path) from None


def _standard_guess(spec):
    from stx.core.registration import guess_from_correspondences, matched_paths
    from stx.plugins.chains import declared_motions

    names = [n.strip() for n in spec.split(",")]
    if len(names) != 2 or not all(names):
        raise click.BadParameter("expected two platform names A,B", param_hint="--init-from-standard")
    reg = registry()
    a, b = reg.platform(names[0]), reg.platform(names[1])
    p, q, _ = matched_paths(a, b, declared_motions(reg, a.name, b.name))
    return guess_from_correspondences(p, q)


def _plot_title(out: dict) -> str:
    """The figure's title: the similarity found and how well it fits."""
    import math

    from stx.core.sim3 import Sim3

    angle = math.degrees(Sim3.from_dict(out).rotation_angle())
    shift = " ".join(f"{1000 * v:+.0f}" for v in out["translation"])
    return (f"{out['source']} -> {out['target']}: scale {out['scale']:.4f}, rotation "
            f"{angle:.1f} deg, translation ({shift}) mm\nrms {1000 * out['rms']:.1f} mm, "
            f"inliers {100 * out['inlier_fraction']:.1f} % of the source points, "
            f"{out['iterations']} iterations")
