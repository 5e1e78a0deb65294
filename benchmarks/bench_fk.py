"""Forward kinematics throughput (issue 2, requirement 4) and potential trajectories (issue 4, req. 1).

Targets: at least 1e5 configurations per second for the 7-joint Baxter
chain; 10,000 potential trajectories of 100 samples in at most 5 s. The
baseline is the literal per-configuration product of the thesis's DH
matrices (eq. 3.6) in numpy, the way most DH code is written.

Run: python benchmarks/bench_fk.py
"""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _timing import median_seconds  # noqa: E402

from stx.adapters.baxter import BaxterRightArm  # noqa: E402
from stx.adapters.baxter.platform import DH_TABLE_MM  # noqa: E402
from stx.core.kinematics import dh_transform  # noqa: E402


def per_configuration_loop(q, rows):
    out = np.empty((len(q), 4, 4))
    for i, qi in enumerate(q):
        t = np.eye(4)
        for (offset, d, a, alpha), v in zip(rows, qi):
            t = t @ dh_transform(v + offset, d, a, alpha)
        out[i] = t
    return out


def main():
    robot = BaxterRightArm(frame="s0")
    rows = [(o, (d if d is not None else 229.525) / 1000, a / 1000, al) for o, d, a, al in DH_TABLE_MM]
    rng = np.random.default_rng(0)
    q = rng.uniform(robot.limits.lower, robot.limits.upper, size=(200_000, 7))
    small = q[:2000]
    np.testing.assert_allclose(per_configuration_loop(small[:50], rows), robot.fk(small[:50]), atol=1e-12)

    t_loop = median_seconds(lambda: per_configuration_loop(small, rows), repeats=3)
    t_fk = median_seconds(lambda: robot.fk(q))
    t_pos = median_seconds(lambda: robot.tool_positions(q))
    t_all = median_seconds(lambda: robot.fk_all(q[:50_000]))
    t_jac = median_seconds(lambda: robot.jacobian(q[:50_000]))
    t_pot = median_seconds(lambda: BaxterRightArm().potential_trajectories(10_000, 100, seed=0), repeats=3)

    rate = lambda n, t: n / t  # noqa: E731
    print("Forward kinematics, Baxter 7-joint chain (median of runs, configurations/s)")
    print(f"  per-configuration DH product (eq. 3.6 loop): {rate(len(small), t_loop):>12,.0f}")
    print(f"  stx fk (4x4 tool pose):                      {rate(len(q), t_fk):>12,.0f}"
          f"   x{t_loop / len(small) / (t_fk / len(q)):.0f} faster  (target >= 100,000)")
    print(f"  stx tool_positions:                          {rate(len(q), t_pos):>12,.0f}")
    print(f"  stx fk_all (8 frames):                       {rate(50_000, t_all):>12,.0f}")
    print(f"  stx jacobian (6x7):                          {rate(50_000, t_jac):>12,.0f}")
    print(f"Potential trajectories, Baxter, 10,000 x 100 samples: {t_pot:.2f} s (target <= 5 s)")


if __name__ == "__main__":
    main()
