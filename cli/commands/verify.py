"""``stx verify``: read a written program back and check it against the robot's limits."""

import click

from ..common import cell_option, echo_json, make_platform, param_option, plot_path, registry


@click.command(name="verify")
@click.argument("program", type=click.Path(exists=True, dir_okay=False))
@click.option("--to", "platform", required=True, help="Platform the program is for.")
@click.option("--json", "as_json", is_flag=True, help="One JSON object on stdout.")
@cell_option
@click.option("--plot", type=click.Path(dir_okay=False), callback=plot_path,
              help="Draw the tool path and the joint speeds to FILE.png.")
@param_option
def command(program, platform, as_json, cell, plot, params):
    """Check PROGRAM (a job or playback file) against the platform's limits.

    Reads the file back with the platform's controller, converts it to joint
    angles and times, checks every position against the joint limits and
    every segment's implied speed (and each stored velocity, when the file
    has them) against the velocity limits, and reports
    the tool path. With --cell, the joint moves between the positions must
    keep the arm (its tool point and moving joints) inside the box. Exit
    code 1 when anything is violated.
    """
    from stx.core.cell import point_name
    from stx.core.verification import verify_trajectory

    plat = make_platform(platform, params)
    reg = registry()
    if not reg.drives(plat.name):
        robots = ", ".join(sorted(p.name for p in reg.platforms() if reg.drives(p.name)))
        raise click.BadParameter(f"{plat.name!r} runs no programs to verify (no controller "
                                 f"drives it); robots with programs: {robots}",
                                 param_hint="--to")
    controller = reg.controller(plat)
    where = None
    if hasattr(controller, "read_located"):  # the file and line of each sample
        trajectory, where = controller.read_located(program)
    else:
        trajectory = controller.read(program)
    report = verify_trajectory(plat, trajectory, cell=cell)
    if where is not None:
        for v in report.violations:
            v["where"] = where[v["sample"]]
    data = report.to_dict()
    if plot:
        from stx.core.verification_plot import plot_verification

        data["plot"] = str(plot_verification(plat, report, plot, cell, program=program))
    if as_json:
        echo_json({"program": program, "platform": plat.name, **data})
    else:
        click.echo(f"{program}: {data['frames']} positions, {data['duration']:.3f} s, "
                   f"{'OK' if report.ok else f'{len(report.violations)} VIOLATIONS'}")
        for name, m in data["margins"].items():
            click.echo(f"  {name:>6}: position margin {m['position']:+.4f} rad, "
                       f"speed {100 * m['velocity_fraction']:5.1f} % of limit")
        tp = data["tool_path"]
        click.echo("  tool path from " + " ".join(f"{v:.4f}" for v in tp["start"]) +
                   " to " + " ".join(f"{v:.4f}" for v in tp["end"]) + " m")
        if report.cell is not None:
            click.echo(f"  cell ({report.cell.cell.describe()}): "
                       + ("inside" if report.cell.ok else
                          f"left by {report.cell.outside} samples of the joint moves, worst "
                          f"{1000 * report.cell.worst_distance:.1f} mm outside"))
        for v in report.violations[:10]:
            if v["kind"] == "cell":
                at = f" ({v['where']})" if "where" in v else ""
                click.echo(f"  violation: position {v['sample']}{at} or the move after it: "
                           f"{point_name(v['joint'])} "
                           f"{1000 * v['value']:.1f} mm outside the cell", err=True)
                continue
            at = f" ({v['where']})" if "where" in v else ""
            click.echo(f"  violation: sample {v['sample']}{at} joint {v['joint']} {v['kind']} "
                       f"{v['value']:.6g} beyond {v['limit']:.6g}", err=True)
    if not report.ok:
        raise click.exceptions.Exit(1)
