"""Transfer a demonstration to a robot known only by its URDF file.

    python examples/urdf_robot.py ROBOT.urdf [CLIP.amc] [--asf FILE] [--name NAME]
                                  [--tip LINK] [--ahead X,Y,Z] [--out FILE]
                                  [--orientation source|fixed|free] [--trajectories N]

The robot becomes an stx platform (:class:`stx.core.urdf_platform.UrdfPlatform`:
the file's chain, joint limits and speeds; :func:`stx.plugins.urdf.urdf_plugin`),
registered onto Baxter by the standard motions stx builds from its chain, and
driven by the generic controller (``stx transfer --to ROBOT.urdf`` does the same
from the command line): the program is a trajectory CSV (or, with ``--out X.json``, a ROS
JointTrajectory). For example the ROS-Industrial Motoman MH5::

    python examples/urdf_robot.py ../shared/data/robots/motoman_mh5/mh5.urdf --out mh5.csv

Without a clip it transfers stx's built-in demonstration (a human wiping a
window). Registrations and dictionaries are cached under $STX_HOME.
"""

import argparse
from pathlib import Path

from stx.plugins.registry import load_registry
from stx.plugins.transfer import Transfer
from stx.plugins.urdf import urdf_plugin


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("urdf", help="the robot's URDF file")
    parser.add_argument("clip", nargs="?", help="a CMU AMC clip (default: the built-in demonstration)")
    parser.add_argument("--asf", help="the clip's ASF skeleton")
    parser.add_argument("--name", help="the platform's name (default: the file's robot name)")
    parser.add_argument("--tip", help="the tool link (default: the end of the longest chain)")
    parser.add_argument("--ahead", default="1,0,0",
                        help="the arm's forward direction in its base frame, X,Y,Z")
    parser.add_argument("--out", default="robot.csv", help="the program (.csv or .json)")
    parser.add_argument("--trajectories", type=int, default=10000,
                        help="potential trajectories for dictionaries learned on first use")
    parser.add_argument("--orientation", choices=("source", "fixed", "free"),
                        help="the tool's orientation (default: the hand's, when the source has it)")
    args = parser.parse_args(argv)
    ahead = [float(v) for v in args.ahead.split(",")]

    # the same as naming the file where a platform goes (Transfer().run(..., "ROBOT.urdf")),
    # with a name and an ahead of one's choice
    plugin = urdf_plugin(Path(args.urdf), args.tip, args.name, ahead)
    registry = load_registry(plugins=[(plugin.platform_name, plugin)])
    stx = Transfer(registry, dictionary_params={"n_trajectories": args.trajectories})
    recording = stx.load(args.clip, platform="human", asf=args.asf)
    result = stx.run(recording, plugin.platform_name, Path(args.out), orientation=args.orientation,
                     fit_workspace=True)
    r = result.report
    print(f"{r['frames']} frames via {' -> '.join(r['path'])}, reached "
          f"{100 * r['reachable_fraction']:.1f} %, time scale {r['time_scale']:.2f}, "
          f"max deviation {1000 * r['max_deviation']:.2f} mm, wrote {', '.join(r['outputs'])}")
    if "fit_workspace" in r:
        print("  ", r["fit_workspace"]["message"])
    return result


if __name__ == "__main__":
    main()
