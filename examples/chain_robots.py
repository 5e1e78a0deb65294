"""Chain robots from a script: a human demonstration to Baxter, Baxter's program to the HP3JC.

    python examples/chain_robots.py [CLIP.amc] [--out DIR] [--trajectories N] [--floor Z]
                                    [--orientation source|fixed|free] [--fit-workspace]

Without a clip it uses stx's built-in demonstration. It writes Baxter's
joint_recorder CSV, then reads that CSV back as a Baxter *source* and
transfers it on to the Motoman HP3JC as INFORM jobs, and prints what each
step did. The tool's orientation is left free by default (a boxer's hand
turns further than either robot's wrist); ``--fit-workspace`` scales and
shifts a path the arms cannot reach into their workspaces. With ``--floor Z``
the HP3JC's arm is kept above z = Z metres in its base frame (a cell), the
path shifted and scaled into it if need be. Dictionaries and registrations
are learned on first use and cached under $STX_HOME. A step that cannot be
done (a path out of reach, say) is one line on stderr and exit code 1 or 2.
"""

import argparse
import sys
from pathlib import Path

from stx.core.cell import Cell
from stx.core.errors import StxError
from stx.plugins.transfer import Transfer


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("clip", nargs="?", help="a CMU AMC clip (default: the built-in demonstration)")
    parser.add_argument("--out", default=".", help="folder for the programs")
    parser.add_argument("--trajectories", type=int, default=10000,
                        help="potential trajectories for dictionaries learned on first use")
    parser.add_argument("--floor", type=float, help="keep the HP3JC above z = FLOOR metres")
    parser.add_argument("--orientation", choices=("source", "fixed", "free"), default="free",
                        help="the tool orientation policy of both steps (default free)")
    parser.add_argument("--fit-workspace", action="store_true",
                        help="scale and shift a path out of reach into each robot's workspace")
    args = parser.parse_args(argv)
    out = Path(args.out)
    try:
        return chain(args, out)
    except StxError as exc:  # one line, as stx's own commands say it
        print(f"Error: {' '.join(str(exc).split())}", file=sys.stderr)
        raise SystemExit(exc.exit_code) from None


def chain(args, out: Path):
    """Human -> Baxter, then Baxter's program -> HP3JC; returns both TransferResults."""
    stx = Transfer(dictionary_params={"n_trajectories": args.trajectories})
    human = stx.load(args.clip, platform="human")                    # a Recording
    to_baxter = stx.run(human, "baxter", out / "demo_baxter.csv",    # human -> baxter
                        orientation=args.orientation, fit_workspace=args.fit_workspace)
    print("human -> baxter:", summary(to_baxter.report))

    baxter = stx.load(to_baxter.outputs[0], platform="baxter")       # Baxter's program as a source
    cell = None if args.floor is None else Cell.parse([f"z>={args.floor}"])
    to_motoman = stx.run(baxter, "motoman", out / "DEMO.JBI", orientation=args.orientation,
                         cell=cell, fit_workspace=args.fit_workspace or cell is not None)
    print("baxter -> motoman:", summary(to_motoman.report))
    if "fit_workspace" in to_motoman.report:
        print("  ", to_motoman.report["fit_workspace"]["message"])
    return to_baxter, to_motoman


def summary(report: dict) -> str:
    return (f"{report['frames']} frames via {' -> '.join(report['path'])}, "
            f"time scale {report['time_scale']:.2f}, "
            f"max deviation {1000 * report['max_deviation']:.2f} mm, wrote {', '.join(report['outputs'])}")


if __name__ == "__main__":
    main()
