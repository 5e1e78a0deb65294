"""``stx fk``: forward kinematics of a platform at one joint vector."""

import click

from ..common import echo_json, make_platform, param_option, parse_floats


def _format(point) -> str:
    # round first so that -1e-17 prints as 0.000000, not -0.000000
    return " ".join(f"{round(float(v), 6) + 0.0:>10.6f}" for v in point)


@click.command(name="fk", context_settings={"ignore_unknown_options": True})
@click.argument("platform")
@click.argument("angles", nargs=-1, required=True)
@click.option("--degrees", is_flag=True, help="Angles are in degrees (default radians).")
@click.option("--all-joints", is_flag=True, help="Also print every joint's position.")
@click.option("--json", "as_json", is_flag=True, help="One JSON object on stdout.")
@param_option
def command(platform, angles, degrees, all_joints, as_json, params):
    """Tool point of PLATFORM at joint ANGLES (Q1,Q2,...), in metres, base frame.

    Negative angles need no quoting: stx fk motoman 0,-0.5,0,0,0,0.
    """
    import numpy as np

    plat = make_platform(platform, params)
    q = np.array(parse_floats(angles, len(plat.joint_names), f"{plat.name} joint vector",
                              "ANGLES"))
    if degrees:
        q = np.radians(q)
    frames = plat.fk_all(q)
    tool = frames[-1]
    outside = [n for n, v, lo, hi in zip(plat.joint_names, q, plat.limits.lower,
                                         plat.limits.upper) if not lo <= v <= hi]
    if as_json:
        out = {"platform": plat.name, "position": tool[:3, 3].tolist(),
               "rotation": tool[:3, :3].tolist(), "outside_limits": outside}
        if all_joints:
            out["joints"] = {n: frames[k, :3, 3].tolist() for k, n in enumerate(plat.joint_names)}
        echo_json(out)
        return
    if all_joints:
        for k, name in enumerate(plat.joint_names):
            click.echo(f"{name:>6}: " + _format(frames[k, :3, 3]))
    click.echo("  tool: " + _format(tool[:3, 3]) + "  (m)")
    if outside:
        click.echo(f"warning: outside the joint limits: {', '.join(outside)}", err=True)
