"""``stx stream``: send a trajectory file's setpoints to CAN-bus drives (CANopen style)."""

import sys

import click

from ..common import cell_option, echo_json, make_platform, param_option, registry


def _infer_robot(path):
    """(platform, trajectory) of the one controller that reads ``path``."""
    from pathlib import Path

    from stx.core.errors import InputError, StxError

    reg = registry()
    suffix = Path(path).suffix.lower()
    found, reasons = [], []
    for info in reg.platforms():
        try:
            controller = reg.controller(info.name)
        except InputError:
            continue  # a platform with no program writer
        if suffix not in getattr(controller, "formats", ()):
            continue
        try:
            found.append((controller.platform, controller.read(path)))
        except StxError as exc:
            reasons.append(f"{info.name}: {exc}")
    if len(found) == 1:
        return found[0]
    if not found:
        why = f" ({'; '.join(reasons)})" if reasons else ""
        raise InputError(f"no robot's controller reads this file{why}; name one with --robot",
                         source=path)
    names = ", ".join(p.name for p, _ in found)
    raise InputError(f"robots {names} all read this file; choose one with --robot", source=path)


@click.command(name="stream")
@click.argument("trajectory", type=click.Path(exists=True, dir_okay=False))
@click.option("--interface", required=True, help="python-can interface (socketcan, pcan, virtual, ...).")
@click.option("--channel", required=True, help="Channel of that interface (can0, PCAN_USBBUS1, ...).")
@click.option("--rate", type=float, default=None,
              help="Cycles per second, at most what a 1 Mbit/s bus carries (1388 for 7 joints) "
                   "(default: the CAN config's, else the robot's controller rate).")
@click.option("--robot", default=None, help="Robot the file is for (default: the one whose controller reads it).")
@click.option("--can-config", "can_config", type=click.Path(exists=True, dir_okay=False),
              help="JSON: node_ids, counts_per_radian, rate_hz, sync_id, rpdo_base (per robot).")
@click.option("--realtime/--no-realtime", default=True, show_default=True,
              help="Pace cycles in real time, or send them as fast as the bus takes them.")
@cell_option
@click.option("--json", "as_json", is_flag=True, help="One JSON object on stdout.")
@param_option
def command(trajectory, interface, channel, rate, robot, can_config, realtime, cell, as_json,
            params):
    """Stream TRAJECTORY (a playback CSV, trajectory JSON or any program a
    robot's controller reads) to CAN-bus drives.

    Each cycle sends one RPDO per joint (COB-ID 0x200 + node id, the target
    position as an int32 little-endian count) and then a SYNC (COB-ID 0x080).
    Defaults: node ids 1..n in joint order, 2^20 counts per revolution,
    the robot's controller rate. A trajectory beyond the robot's limits, or
    one whose motion leaves the --cell box, is refused before anything is sent.
    """
    from dataclasses import replace

    from stx.adapters.baxter.can_stream import (CanConfig, open_bus, plan_stream, rate_problem,
                                                send_plan)
    from stx.core.cell import check_program
    from stx.core.errors import LimitError

    if robot is not None:
        plat = make_platform(robot, params)
        traj = registry().controller(plat).read(trajectory)
    else:
        plat, traj = _infer_robot(trajectory)
        if params:  # the robot is known now: its model with the -p parameters reads the file
            plat = make_platform(plat.name, params)
            traj = registry().controller(plat).read(trajectory)
    config = CanConfig.load(can_config, plat) if can_config else CanConfig.defaults(plat)
    if rate is not None:
        problem = rate_problem(rate, len(config.joint_names))
        if problem:
            raise click.BadParameter(problem, param_hint="--rate")
        config = replace(config, rate_hz=rate)
    if cell is not None:
        try:
            check_program(plat, traj.positions, cell, "sample")
        except LimitError as exc:
            raise LimitError(f"refusing to stream the trajectory: {exc}") from None
    plan = plan_stream(traj, plat, config, source=trajectory)
    bus = open_bus(interface, channel)
    try:
        if as_json or not realtime:
            report = send_plan(plan, bus, realtime=realtime)
        else:
            with click.progressbar(length=len(plan.t), label=f"streaming to {interface}:{channel}",
                                   file=sys.stderr) as bar:
                report = send_plan(plan, bus, realtime=realtime, on_cycle=lambda k: bar.update(1))
    finally:
        bus.shutdown()
    if as_json:
        echo_json({"trajectory": trajectory, "robot": plat.name, "interface": interface,
                   "channel": channel, **report, "config": config.to_dict()})
    else:
        click.echo(f"{trajectory}: {report['cycles']} cycles at {config.rate_hz:g} Hz "
                   f"({report['frames']} frames, {report['planned_seconds']:.3f} s of motion) "
                   f"sent to {plat.name} on {interface}:{channel}"
                   + (f", {report['late_cycles']} late cycles" if realtime else ""))
