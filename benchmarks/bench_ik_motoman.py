"""HP3JC inverse kinematics throughput and accuracy (issue 6, requirement 1).

Target: at least 50,000 poses/s with position error <= 0.01 mm. Peers, in
the same run on the same poses, solving frame by frame warm-started from the
previous frame: CasADi + IPOPT (the issue quotes ~1,000 poses/s) and, when
``roboticstoolbox-python`` is installed (benchmark only, not a dependency of
stx), its C++ ``ik_LM`` (~1,700 poses/s quoted).

Poses: a smooth 40 s, 4,840-frame joint path of the HP3JC (the length of
CMU clip 13_17 at 120 Hz) through its forward kinematics, so every pose is
reachable and the true joints are known. stx solves the whole path (all 8
branches, continuous branch choice, R/T unwrapping); the peers solve a
prefix of it frame by frame.

Run: python benchmarks/bench_ik_motoman.py [--peer-frames N]
"""

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _timing import median_seconds  # noqa: E402

from stx.adapters.motoman import MotomanHP3JC  # noqa: E402
from stx.adapters.motoman.closed_form import HP3JCGeometry, all_branches  # noqa: E402
from stx.adapters.motoman.ik import solve_poses  # noqa: E402
from stx.adapters.motoman.platform import DH_TABLE_MM  # noqa: E402


def demo_path(robot, n=4840, duration=40.0, seed=3):
    rng = np.random.default_rng(seed)
    t = np.linspace(0, duration, n)
    lo, hi = robot.limits.lower, robot.limits.upper
    q = (lo + hi) / 2 + (hi - lo) / 2 * 0.5 * np.sin(
        np.outer(t, rng.uniform(0.05, 0.3, 6)) + rng.uniform(0, 6, 6))
    return t, q, robot.fk(q)


def dh_rows(robot):
    p = robot.parameters
    rows = []
    for i, (offset, d, a, alpha) in enumerate(DH_TABLE_MM):
        if d is None:
            d = p["base_height"] * 1000 if i == 0 else -(p["flange"] + p["tool_length"]) * 1000
        rows.append((offset, d / 1000, a / 1000, alpha))
    return rows


def errors_mm(robot, q, poses):
    return np.linalg.norm(robot.fk(q)[:, :3, 3] - poses[:, :3, 3], axis=1) * 1000


def casadi_solver(robot):
    import casadi as ca

    q = ca.SX.sym("q", 6)
    target = ca.SX.sym("T", 12)
    m = ca.SX.eye(4)
    for k, (offset, d, a, alpha) in enumerate(dh_rows(robot)):
        th = q[k] + offset
        link = ca.vertcat(
            ca.horzcat(ca.cos(th), -ca.sin(th) * np.cos(alpha), ca.sin(th) * np.sin(alpha), a * ca.cos(th)),
            ca.horzcat(ca.sin(th), ca.cos(th) * np.cos(alpha), -ca.cos(th) * np.sin(alpha), a * ca.sin(th)),
            ca.horzcat(0, np.sin(alpha), np.cos(alpha), d),
            ca.horzcat(0, 0, 0, 1))
        m = m @ link
    pos_err = m[:3, 3] - target[9:12]
    rot_err = ca.reshape(m[:3, :3], 9, 1) - target[:9]
    cost = ca.sumsqr(pos_err) + 0.01 * ca.sumsqr(rot_err)
    solver = ca.nlpsol("ik", "ipopt", {"x": q, "p": target, "f": cost},
                       {"ipopt.print_level": 0, "print_time": False, "ipopt.tol": 1e-14,
                        "ipopt.acceptable_tol": 1e-12, "ipopt.sb": "yes"})
    lo, hi = robot.limits.lower, robot.limits.upper

    def solve(poses, q0):
        out = np.empty((len(poses), 6))
        x = q0
        for i, pose in enumerate(poses):
            par = np.concatenate([pose[:3, :3].ravel(order="F"), pose[:3, 3]])
            x = np.asarray(solver(x0=x, p=par, lbx=lo, ubx=hi)["x"]).ravel()
            out[i] = x
        return out

    return solve


def rtb_solver(robot):
    try:
        import roboticstoolbox as rtb
    except Exception as exc:  # not installed, or broken: say so and skip
        return None, f"{type(exc).__name__}: {exc}"
    links = [rtb.RevoluteDH(d=d, a=a, alpha=alpha, offset=offset, qlim=[lo, hi])
             for (offset, d, a, alpha), lo, hi in zip(dh_rows(robot), robot.limits.lower,
                                                      robot.limits.upper)]
    arm = rtb.DHRobot(links, name="hp3jc")
    q = np.random.default_rng(0).uniform(robot.limits.lower, robot.limits.upper, 6)
    if not np.allclose(np.asarray(arm.fkine(q)), robot.fk(q), atol=1e-9):
        return None, "the Robotics Toolbox model does not match stx's HP3JC"

    def solve(poses, q0):
        out = np.empty((len(poses), 6))
        x = q0
        for i, pose in enumerate(poses):
            sol = arm.ik_LM(pose, q0=x, joint_limits=True, tol=1e-12)
            x = np.asarray(sol[0])
            out[i] = x
        return out

    return solve, None


def timed(fn, repeats):
    times = []
    result = None
    for _ in range(repeats):
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), result


def describe(err):
    return (f"median {np.median(err):.2e} mm, max {err.max():.2e} mm, "
            f"<= 0.01 mm on {100 * np.mean(err <= 0.01):.1f} %")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--peer-frames", type=int, default=400,
                        help="frames of the path the frame-by-frame peers solve")
    args = parser.parse_args()
    robot = MotomanHP3JC()
    t, q_true, poses = demo_path(robot)
    pos, rot = poses[:, :3, 3].copy(), poses[:, :3, :3].copy()
    n = len(t)

    t_path = median_seconds(lambda: solve_poses(robot, pos, rot, t=t), repeats=5)
    result = solve_poses(robot, pos, rot, t=t)
    geom = HP3JCGeometry(robot)
    rng = np.random.default_rng(1)
    q_many = rng.uniform(robot.limits.lower, robot.limits.upper, (100_000, 6))
    many = robot.fk(q_many)
    p_many, r_many = many[:, :3, 3].copy(), many[:, :3, :3].copy()
    t_closed = median_seconds(lambda: all_branches(geom, p_many, r_many), repeats=5)

    print(f"HP3JC IK, {n} poses of a smooth 40 s joint path (median of 5 runs)")
    print(f"  stx solve_poses (8 branches, continuous choice): {n / t_path:>10,.0f} poses/s"
          f"   (target >= 50,000)")
    print(f"      position error {describe(result.position_error * 1000)}; "
          f"valid {result.valid.mean() * 100:.1f} %; largest joint step "
          f"{np.degrees(result.largest_step()['value']):.3f} deg; "
          f"max |q - q_true| {np.abs(result.q - q_true).max():.1e} rad")
    print(f"  stx closed form only, 100,000 random poses x 8:  {1e5 / t_closed:>10,.0f} poses/s")

    m = min(args.peer_frames, n)
    sub = poses[:m]
    solve = casadi_solver(robot)
    solve(sub[:5], q_true[0])                      # warm-up (JIT of the expression graph)
    t_cas, q_cas = timed(lambda: solve(sub, q_true[0]), 3)
    print(f"  CasADi + IPOPT, frame by frame, {m} frames:      {m / t_cas:>10,.0f} poses/s"
          f"   stx x{(m / t_cas) and (n / t_path) / (m / t_cas):.0f}")
    print(f"      position error {describe(errors_mm(robot, q_cas, sub))}")

    rtb_solve, why = rtb_solver(robot)
    if rtb_solve is None:
        print(f"  Robotics Toolbox ik_LM: skipped ({why})")
    else:
        rtb_solve(sub[:5], q_true[0])
        t_rtb, q_rtb = timed(lambda: rtb_solve(sub, q_true[0]), 3)
        print(f"  Robotics Toolbox ik_LM (C++), {m} frames:       {m / t_rtb:>10,.0f} poses/s"
              f"   stx x{(n / t_path) / (m / t_rtb):.0f}")
        print(f"      position error {describe(errors_mm(robot, q_rtb, sub))}")


if __name__ == "__main__":
    main()
