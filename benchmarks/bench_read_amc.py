"""Reading a CMU clip into the arm path (issue 3, requirement 8).

Target: ``13_17.amc`` (3.8 MB, 4,840 frames) with ``13.asf`` to the right
arm's path (parse, unwrap, glitch repair, zero-phase filter, forward
kinematics) in at most 0.5 s, median of 5 runs. The peer is the usual way
ASF/AMC readers are written in Python (as in CalciferZh/AMCParser): one dict
of values per frame, then per frame and per bone a 3x3 product
C Rz Ry Rx C^-1 down the chain; no cleaning at all. Both give the same raw
hand path (checked below).

Run: python benchmarks/bench_read_amc.py [path/to/shared/data]
"""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _timing import median_seconds  # noqa: E402

from stx.adapters.human.arm import ARM_BONES  # noqa: E402
from stx.adapters.human.asf import parse_asf  # noqa: E402
from stx.adapters.human.cmu import read_amc  # noqa: E402
from stx.core.kinematics import rot_x, rot_y, rot_z  # noqa: E402

TARGET_S = 0.5


def per_frame_reader(amc_path, skeleton):
    """Frames as dicts, then per-frame, per-bone matrix products: hand end points (n, 3)."""
    frames, current = [], None
    with open(amc_path) as handle:
        for line in handle:
            parts = line.split()
            if not parts or parts[0].startswith(("#", ":")):
                continue
            if len(parts) == 1 and parts[0].isdigit():
                current = {}
                frames.append(current)
            else:
                current[parts[0]] = [float(v) for v in parts[1:]]
    rotate = {"rx": rot_x, "ry": rot_y, "rz": rot_z}
    out = np.empty((len(frames), 3))
    for i, frame in enumerate(frames):
        g, p = np.eye(3), np.zeros(3)
        for name in ARM_BONES:
            bone = skeleton.bones[name]
            m = np.eye(3)
            for dof, value in zip(bone.dofs, frame[name]):
                m = rotate[dof](np.radians(value)) @ m
            g = g @ bone.axis @ m @ bone.axis.T
            p = p + g @ bone.offset
        out[i] = p
    return out


def main():
    data = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parents[1].parent / "shared" / "data"
    amc, asf = data / "cmu" / "13_17.amc", data / "cmu" / "13.asf"
    skeleton = parse_asf(asf)
    raw = read_amc(amc, asf=asf, raw=True, repair_glitches=False)
    np.testing.assert_allclose(per_frame_reader(amc, skeleton), raw.path.positions, atol=1e-9)

    full = median_seconds(lambda: read_amc(amc, asf=asf), repeats=5)
    parse_only = median_seconds(lambda: read_amc(amc, asf=asf, raw=True, repair_glitches=False),
                                repeats=5)
    peer = median_seconds(lambda: per_frame_reader(amc, skeleton), repeats=5)
    print(f"13_17.amc + 13.asf -> right-arm path, {raw.notes['frames']} frames, median of 5 runs")
    print(f"  stx read_amc (parse, unwrap, glitch repair, filter, FK): {full:7.3f} s"
          f"   target <= {TARGET_S} s: {'OK' if full <= TARGET_S else 'MISSED'}")
    print(f"  stx read_amc --raw, no glitch repair (parse + FK)      : {parse_only:7.3f} s")
    print(f"  per-frame dict parser + per-bone matrices (peer)       : {peer:7.3f} s"
          f"   ({peer / full:.1f}x the full stx pipeline)")


if __name__ == "__main__":
    main()
