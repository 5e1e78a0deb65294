"""``stx retime``: joint waypoints to a jerk-limited trajectory within the robot's limits."""

import click

from ..common import (STOPPED_PIECES, Progress, distinct_files, echo_json, make_platform,
                      output_path, param_option, plot_path)


@click.command(name="retime")
@click.argument("path", type=click.Path(exists=True, dir_okay=False))
@click.option("--robot", "robot", required=True, help="Platform whose joints and limits apply.")
@click.option("-o", "--output", required=True, type=click.Path(dir_okay=False),
              callback=output_path,
              help="Trajectory CSV to write: t (s), then the joint angles (rad).")
@click.option("--rate", type=float, default=None, metavar="HZ",
              help="Samples per second, at most 1000 (the rate the motion is checked at) "
                   "[default: the robot's controller rate].")
@click.option("--limits", "limits_file", type=click.Path(exists=True, dir_okay=False),
              help='JSON overriding limits per joint: {"joint": {"velocity": .., '
                   '"acceleration": .., "jerk": ..}}, any subset, SI units.')
@click.option("--speed-scale", type=float, default=1.0, show_default=True, metavar="F",
              help="Scale velocity by F, acceleration by F^2 and jerk by F^3 (0.01 <= F <= 1: "
                   "the motion up to 100 times as long).")
@click.option("--json", "as_json", is_flag=True, help="One JSON object on stdout.")
@click.option("--plot", type=click.Path(dir_okay=False), callback=plot_path, metavar="FILE.png",
              help="Draw the joints' positions, velocities, accelerations and jerks against "
                   "their limits to FILE.png.")
@param_option
def command(path, robot, output, rate, limits_file, speed_scale, as_json, plot, params):
    """Retime the joint waypoints in PATH (CSV: a header of the robot's joint
    names, one row per waypoint, radians) into a trajectory that starts and
    ends at rest, follows the spline through the waypoints and never exceeds a
    joint's position, velocity, acceleration or jerk limit (checked at 1 kHz
    before anything is written).
    """
    distinct_files(PATH=path, **{"-o": output, "--plot": plot})
    import math

    from stx.core.limits import MIN_SPEED_SCALE
    from stx.core.retiming import retime_scaled
    from stx.core.retiming.check import CHECK_RATE
    from stx.core.retiming.files import read_columns, read_limit_overrides, write_trajectory_csv
    from stx.core.retiming.retimer import validate

    plat = make_platform(robot, params)
    if rate is None:
        rate = float(type(plat).controller_rate)
    if not (math.isfinite(rate) and 1 <= rate <= CHECK_RATE):
        raise click.BadParameter(f"{rate!r} is not a rate in [1, {CHECK_RATE:g}] Hz (the motion "
                                 f"is checked at {CHECK_RATE:g} Hz; faster samples would be "
                                 "unchecked)", param_hint="--rate")
    if not (math.isfinite(speed_scale) and MIN_SPEED_SCALE <= speed_scale <= 1):
        raise click.BadParameter(f"{speed_scale!r} is not in [{MIN_SPEED_SCALE:g}, 1] (at "
                                 f"{MIN_SPEED_SCALE:g} the motion takes {1 / MIN_SPEED_SCALE:g} "
                                 "times as long)", param_hint="--speed-scale")
    limits = plat.limits
    if limits_file:
        limits = limits.with_overrides(read_limit_overrides(limits_file, limits.joint_names))
    waypoints, lines = read_columns(path, limits.joint_names, "joints")
    validate(waypoints, limits, source=path, lines=lines)

    bar = Progress()  # drawn from the first report: a motion refused at once is one line
    try:
        result = retime_scaled(waypoints, limits, speed_scale,
                               progress=lambda fraction: bar(int(1000 * fraction), 1000,
                                                             "retiming"))
        bar(1000, 1000, "retiming")
    finally:
        bar.close()
    trajectory = result.to_trajectory(rate)
    write_trajectory_csv(output, trajectory)
    if plot:
        from pathlib import Path

        from stx.core.retiming.plot import plot_retimed

        plot_retimed(result, plot, title=f"{Path(path).name} retimed for {plat.name}"
                     + (f" at speed scale {speed_scale:g}" if speed_scale != 1 else "")
                     + f": {len(waypoints)} waypoints, {result.duration:.2f} s")

    largest = {kind: max(f[kind] for f in result.limit_fractions.values())
               for kind in ("velocity", "acceleration", "jerk")}
    if as_json:
        echo_json({"path": path, "output": output, "robot": plat.name,
                   "waypoints": len(waypoints), "samples": len(trajectory), "rate": rate,
                   "duration": result.duration, "max_deviation": result.max_deviation,
                   "stops": len(result.stop_times), "stop_times": result.stop_times,
                   "stopped_pieces": result.stopped_pieces,
                   "limits": {name: {k: v[k] for k in ("lower", "upper", "velocity",
                                                       "acceleration", "jerk")}
                              for name, v in result.limits.to_dict().items()},
                   "largest_fraction": largest, "limit_fractions": result.limit_fractions,
                   **({"plot": plot} if plot else {})})
        return
    click.echo(f"{output}: {len(trajectory)} samples at {rate:g} Hz, {result.duration:.3f} s "
               f"from {len(waypoints)} waypoints; largest use of the limits: "
               + ", ".join(f"{k} {100 * v:.1f} %" for k, v in largest.items())
               + f"; {result.max_deviation:.1e} rad from the path"
               + (f"; at rest on the way at t = {', '.join(f'{t:.3f}' for t in result.stop_times)} s"
                  if result.stop_times else "")
               + (f"; {STOPPED_PIECES.format(n=result.stopped_pieces)}"
                  if result.stopped_pieces else ""))
