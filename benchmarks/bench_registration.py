"""Scale-ICP against Open3D's point-to-point ICP with scaling (issue 4, requirement 7).

Protocol, per trial: 5,000 HP3JC tool points from random joint angles within
the limits; a random similarity (scale uniform in [0.5, 3], a uniformly
random rotation, a translation of uniformly random direction and length up
to 0.5 m); 1 mm Gaussian noise on the target; 20 % of the target removed,
either at random ("thinning") or beyond a plane of random normal ("planar
cut"); an initial guess off by a rotation of up to 20 degrees (random axis,
about the cloud's centroid) and a scale factor within 10 %. The full cloud
is registered onto the partial one. Success: rotation error below 1 degree,
scale error below 1 %, translation error below 5 mm. 50 trials per case;
both methods get the same trials.

Open3D (a benchmark-only dependency: pip install '.[bench]') runs
``registration_icp`` with ``TransformationEstimationPointToPoint(with_scaling=True)``
and its default convergence criteria (30 iterations), with two
correspondence gates: "wide" (the target's RMS radius: nearly every pair,
like the thesis's plain Scale-ICP) and "gated" (15 % of it). Times are
wall-clock medians over the trials, each trial's time the median of
``REPEATS`` runs.

Also printed: the built-in platform registrations (motoman -> baxter,
human -> baxter) with their residuals and inlier fractions.

Run: python benchmarks/bench_registration.py [--trials N]
"""

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

sys.path.insert(0, str(Path(__file__).parent))

from stx.adapters.motoman import MotomanHP3JC  # noqa: E402
from stx.core.registration import ScaleICP, register_platforms  # noqa: E402
from stx.core.sim3 import Sim3, rotation_about  # noqa: E402

POINTS = 5000
REMOVED = 0.2
NOISE = 0.001
REPEATS = 3
GATES = {"wide": 1.0, "gated": 0.15}  # Open3D's max_correspondence_distance / target RMS radius


def make_trial(robot, rng, case):
    """(source (n, 3), partial target (m, 3), true Sim3, initial guess Sim3)."""
    q = rng.uniform(robot.limits.lower, robot.limits.upper, size=(POINTS, robot.dof))
    source = robot.tool_positions(q)
    direction = rng.normal(size=3)
    direction /= np.linalg.norm(direction)
    true = Sim3(rng.uniform(0.5, 3.0), Rotation.random(random_state=rng).as_matrix(),
                direction * 0.5 * rng.uniform() ** (1 / 3))
    target = true.apply(source) + rng.normal(scale=NOISE, size=source.shape)
    if case == "thinning":
        keep = rng.permutation(POINTS)[:int(round((1 - REMOVED) * POINTS))]
    else:
        normal = rng.normal(size=3)
        height = target @ (normal / np.linalg.norm(normal))
        keep = np.flatnonzero(height <= np.quantile(height, 1 - REMOVED))
    target = target[np.sort(keep)]
    centre = source.mean(axis=0)
    turn = rotation_about(rng.normal(size=3), np.radians(rng.uniform(0.0, 20.0)))
    factor = rng.uniform(0.9, 1.1)
    init = true @ Sim3(factor, turn, centre - factor * turn @ centre)
    return source, target, true, init


def errors(estimate: Sim3, true: Sim3):
    """(rotation error in degrees, relative scale error, translation error in metres)."""
    angle = np.degrees(Sim3(1.0, estimate.rotation @ true.rotation.T, np.zeros(3)).rotation_angle())
    return angle, abs(estimate.scale / true.scale - 1.0), float(np.linalg.norm(
        estimate.translation - true.translation))


def succeeded(estimate, true) -> bool:
    angle, scale, shift = errors(estimate, true)
    return angle < 1.0 and scale < 0.01 and shift < 0.005


def run_stx(source, target, init, seed):
    return ScaleICP(random_state=seed).fit(source, target, init).transform_


def open3d_runner(gate):
    import open3d as o3d

    reg = o3d.pipelines.registration

    def run(source, target, init, seed):
        radius = float(np.sqrt(((target - target.mean(axis=0)) ** 2).sum(axis=1).mean()))
        src = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(source))
        dst = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(target))
        result = reg.registration_icp(
            src, dst, gate * radius, init.as_matrix(),
            reg.TransformationEstimationPointToPoint(with_scaling=True),
            reg.ICPConvergenceCriteria())
        return Sim3.from_matrix(result.transformation)
    return run


def timed(fn, *args):
    times, result = [], None
    for _ in range(REPEATS):
        start = time.perf_counter()
        result = fn(*args)
        times.append(time.perf_counter() - start)
    return result, statistics.median(times)


def compare(trials: int):
    robot = MotomanHP3JC()
    methods = {"stx ScaleICP": run_stx}
    try:
        for name, gate in GATES.items():
            methods[f"Open3D ICP ({name} gate)"] = open3d_runner(gate)
    except ImportError as exc:  # not installed, or its wheel's system libraries missing
        print(f"open3d cannot be imported ({exc}; pip install '.[bench]', and see the "
              "README on libusb); timing stx alone")
    print(f"Scale-ICP benchmark: {POINTS} HP3JC tool points, {trials} trials per case, "
          f"{int(100 * REMOVED)} % of the target removed, 1 mm noise")
    summary = {}
    for case in ("thinning", "planar cut"):
        rng = np.random.default_rng(2024)
        stats = {name: {"ok": 0, "times": []} for name in methods}
        for trial in range(trials):
            source, target, true, init = make_trial(robot, rng, case)
            order = list(methods) if trial % 2 == 0 else list(methods)[::-1]
            for name in order:
                try:
                    estimate, seconds = timed(methods[name], source, target, init, trial)
                except Exception as exc:  # a divergence counts as a failure
                    estimate, seconds = None, np.nan
                    print(f"  {case} trial {trial}: {name} failed: {exc}")
                stats[name]["times"].append(seconds)
                stats[name]["ok"] += estimate is not None and succeeded(estimate, true)
        print(f"\n{case}:")
        print(f"  {'method':<28} {'successes':>10} {'median ms':>10}")
        for name, s in stats.items():
            median = 1000 * np.nanmedian(s["times"])
            print(f"  {name:<28} {s['ok']:>7}/{trials} {median:>10.1f}")
        summary[case] = stats
    return summary


def verdict(summary):
    print("\ntarget: stx succeeds at least as often as Open3D in every case and is no slower")
    for case, stats in summary.items():
        mine = stats["stx ScaleICP"]
        for name, s in stats.items():
            if name == "stx ScaleICP":
                continue
            more = mine["ok"] >= s["ok"]
            faster = np.nanmedian(mine["times"]) <= np.nanmedian(s["times"])
            print(f"  {case:<10} vs {name:<26} successes {'OK' if more else 'MISSED'}, "
                  f"time {'OK' if faster else 'MISSED'} "
                  f"(x{np.nanmedian(s['times']) / np.nanmedian(mine['times']):.2f} the stx time)")


def platform_registrations():
    from stx.adapters.baxter import BaxterRightArm

    pairs = [("motoman", MotomanHP3JC(), ("sweep", "reach", "raise"))]
    try:
        from stx.adapters.human import HumanArm

        pairs.append(("human", HumanArm(), ("sweep", "reach")))
    except ImportError:
        pass
    baxter = BaxterRightArm()
    print("\nPlatform registrations (standard-motion guess, then Scale-ICP on 20,000 "
          "potential-trajectory points each):")
    for name, platform, motions in pairs:
        start = time.perf_counter()
        r = register_platforms(platform, baxter, motions)
        seconds = time.perf_counter() - start
        t = r.transform
        print(f"  {name} -> baxter: scale {t.scale:.4f}, rotation {np.degrees(t.rotation_angle()):.2f} deg, "
              f"translation {np.round(t.translation, 4).tolist()} m")
        print(f"    rms {r.rms * 1000:.1f} mm ({100 * r.relative_rms:.1f} % of Baxter's workspace "
              f"radius), inliers {100 * r.inlier_fraction:.1f} % of {name}'s points and "
              f"{100 * r.target_inlier_fraction:.1f} % of Baxter's, {r.iterations} iterations, "
              f"{seconds:.2f} s; standard motions matched: {', '.join(motions)}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=50)
    args = parser.parse_args()
    summary = compare(args.trials)
    if len(next(iter(summary.values()))) > 1:
        verdict(summary)
    platform_registrations()


if __name__ == "__main__":
    main()
