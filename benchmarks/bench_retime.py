"""Retiming speed and safety against toppra (issue 8, requirement 3).

Data: 20 seeded 7-joint paths of 200 smooth random waypoints (each joint a
sum of five random sinusoids, amplitude 1/k for harmonic k, sampled at 200
points and scaled to +-2.5 rad; position limits +-3 rad). Limits: 2 rad/s
(wrists, the last three joints, 4 rad/s), 5 rad/s^2, 50 rad/s^3.

Reference: toppra (TOPP-RA, the time-optimal path parameterization under
velocity and acceleration limits, which ignores jerk) on the *same*
geometric path, stx's C2 spline through the waypoints, handed to toppra as
its path object; 3000 grid points, interpolation discretization.

Targets: duration at most 1.15 x toppra's (median and worst reported), no
sample over a limit, deviation from the path at most 1e-3 rad, computation
at most 0.5 s per path (median of 3 runs per path). Everything is checked
here independently of stx's built-in check: sampled at 1 kHz, jerk from
finite differences, deviation against a dense scipy polyline of the path.

For context, the naive peers: stopping at every waypoint (one Ruckig
rest-to-rest move per segment, straight lines), and Ruckig through the
waypoints with heuristic waypoint velocities (no intermediate_positions),
whose deviation from the path is shown.

Run: pip install '.[bench]'; python benchmarks/bench_retime.py [paths]
"""

import statistics
import sys
import time
from pathlib import Path

import numpy as np
from ruckig import InputParameter, Result, Ruckig, Synchronization, Trajectory
from scipy.spatial import cKDTree

sys.path.insert(0, str(Path(__file__).parent))
from _timing import median_seconds  # noqa: E402

from stx.core import JointLimits  # noqa: E402
from stx.core.retiming import retime  # noqa: E402
from stx.core.retiming.path import WaypointPath  # noqa: E402

DOF, WAYPOINTS, RATE = 7, 200, 1000.0
VELOCITY = np.array([2.0] * 4 + [4.0] * 3)
ACCELERATION = np.full(DOF, 5.0)
JERK = np.full(DOF, 50.0)
LIMITS = JointLimits([f"j{i}" for i in range(DOF)], np.full(DOF, -3.0), np.full(DOF, 3.0),
                     VELOCITY, ACCELERATION, JERK)


def smooth_random_waypoints(seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    u = np.linspace(0.0, 1.0, WAYPOINTS)
    q = np.zeros((WAYPOINTS, DOF))
    for j in range(DOF):
        for k in range(1, 6):
            q[:, j] += rng.normal() / k * np.sin(2 * np.pi * k * u * rng.uniform(0.5, 1.5)
                                                 + rng.uniform(0, 2 * np.pi))
    return q / np.abs(q).max(axis=0) * 2.5


def toppra_reference(path: WaypointPath):
    """toppra's time-optimal trajectory (velocity + acceleration limits) on stx's path."""
    import toppra
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    class StxPath(toppra.interpolator.AbstractGeometricPath):
        def __call__(self, s, order=0):
            return path(s, order)

        @property
        def dof(self):
            return path.dof

        @property
        def path_interval(self):
            return np.array([0.0, path.length])

    toppra.setup_logging("WARNING")
    constraints = [constraint.JointVelocityConstraint(np.stack([-VELOCITY, VELOCITY], axis=1)),
                   constraint.JointAccelerationConstraint(
                       np.stack([-ACCELERATION, ACCELERATION], axis=1),
                       discretization_scheme=constraint.DiscretizationType.Interpolation)]
    grid = np.linspace(0.0, path.length, 3000)
    return algo.TOPPRA(constraints, StxPath(), gridpoints=grid).compute_trajectory()


def dense_polyline(path: WaypointPath, per_segment: int = 40) -> np.ndarray:
    return path.dense(per_segment)[1]


def distance_to(points, poly, tree):
    _, nearest = tree.query(points, k=4)
    best = np.full(len(points), np.inf)
    for column in nearest.T:
        for offset in (-1, 0):
            i = np.clip(column + offset, 0, len(poly) - 2)
            a, d = poly[i], poly[i + 1] - poly[i]
            w = np.sum((points - a) * d, axis=1) / np.maximum(np.sum(d * d, 1), 1e-300)
            w = np.clip(w, 0, 1)
            best = np.minimum(best, np.linalg.norm(points - (a + w[:, None] * d), axis=1))
    return best


def sampled_fractions(q, v, a):
    """Largest |velocity|, |acceleration| (samples), |jerk| (finite differences) over limits."""
    jerk = np.diff(a, axis=0) * RATE
    return (np.max(np.abs(v) / VELOCITY), np.max(np.abs(a) / ACCELERATION),
            np.max(np.abs(jerk) / JERK))


def check_stx(result, path, poly, tree):
    t = np.arange(int(np.ceil(result.duration * RATE)) + 1) / RATE
    q, v, a = result.sample(t)
    fv, fa, fj = sampled_fractions(q, v, a)
    # finite differences of the positions too: the samples' own derivatives
    fq = np.max(np.abs(np.diff(q, axis=0)) * RATE / VELOCITY)
    inside = np.all(q >= LIMITS.lower - 1e-9) and np.all(q <= LIMITS.upper + 1e-9)
    ok = inside and max(fv, fq) <= 1 + 1e-6 and fa <= 1 + 1e-6 and fj <= 1 + 1e-3
    return ok, (fv, fa, fj), distance_to(q, poly, tree).max()


def stop_at_every_waypoint(q) -> float:
    """Sum of time-optimal jerk-limited straight rest-to-rest moves between waypoints."""
    otg, inp, traj = Ruckig(DOF), InputParameter(DOF), Trajectory(DOF)
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = VELOCITY, ACCELERATION, JERK
    inp.synchronization = Synchronization.Phase  # straight lines
    total = 0.0
    for a, b in zip(q[:-1], q[1:]):
        inp.current_position, inp.target_position = a, b
        inp.current_velocity = inp.current_acceleration = np.zeros(DOF)
        inp.target_velocity = inp.target_acceleration = np.zeros(DOF)
        assert otg.calculate(inp, traj) in (Result.Working, Result.Finished)
        total += traj.duration
    return total


def heuristic_velocities(q, poly, tree):
    """Ruckig state to state through the waypoints with velocities guessed at each.

    The guess: the direction of the neighbouring waypoints, at half the speed
    the tightest velocity limit allows along it; zero acceleration.
    """
    otg, inp, traj = Ruckig(DOF), InputParameter(DOF), Trajectory(DOF)
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = VELOCITY, ACCELERATION, JERK
    direction = np.gradient(q, axis=0)
    direction /= np.maximum(np.linalg.norm(direction, axis=1, keepdims=True), 1e-12)
    speed = 0.5 * np.min(VELOCITY / np.maximum(np.abs(direction), 1e-12), axis=1)
    vel = direction * speed[:, None]
    vel[[0, -1]] = 0.0
    total, deviation = 0.0, 0.0
    for i in range(len(q) - 1):
        inp.current_position, inp.current_velocity = q[i], vel[i]
        inp.target_position, inp.target_velocity = q[i + 1], vel[i + 1]
        inp.current_acceleration = inp.target_acceleration = np.zeros(DOF)
        assert otg.calculate(inp, traj) in (Result.Working, Result.Finished)
        t = np.arange(0.0, traj.duration, 1 / RATE)
        points = np.array([traj.at_time(x)[0] for x in t])
        deviation = max(deviation, distance_to(points, poly, tree).max())
        total += traj.duration
    return total, deviation


def main(paths: int = 20):
    rows = []
    for seed in range(paths):
        q = smooth_random_waypoints(seed)
        path = WaypointPath(q, LIMITS.lower, LIMITS.upper)
        assert len(path.stops) == 2, "the benchmark paths need no stops"
        poly = dense_polyline(path)
        tree = cKDTree(poly)
        result = retime(q, LIMITS)
        seconds = median_seconds(lambda: retime(q, LIMITS), repeats=3)
        ok, fractions, deviation = check_stx(result, path, poly, tree)
        start = time.perf_counter()
        ref = toppra_reference(path)
        toppra_seconds = time.perf_counter() - start
        t = np.arange(int(np.ceil(ref.duration * RATE)) + 1) / RATE
        ref_fractions = sampled_fractions(ref(t), ref(t, 1), ref(t, 2))
        stops = stop_at_every_waypoint(q)
        heuristic, heuristic_dev = heuristic_velocities(q, poly, tree)
        rows.append(dict(seed=seed, stx=result.duration, toppra=ref.duration, ok=ok,
                         fractions=fractions, deviation=deviation, seconds=seconds,
                         toppra_seconds=toppra_seconds, toppra_jerk=ref_fractions[2],
                         toppra_va=max(ref_fractions[:2]), stops=stops, heuristic=heuristic,
                         heuristic_dev=heuristic_dev))
        r = rows[-1]
        print(f"  path {seed:2d}: stx {r['stx']:7.3f} s  toppra {r['toppra']:7.3f} s  "
              f"ratio {r['stx'] / r['toppra']:.3f}  {'ok' if ok else 'VIOLATION'}  "
              f"v/a/j {fractions[0]:.3f}/{fractions[1]:.3f}/{fractions[2]:.3f}  "
              f"dev {deviation:.1e} rad  {seconds:.3f} s", flush=True)

    def summary(key):
        values = [r[key] / r["toppra"] for r in rows]
        return statistics.median(values), max(values), min(values)

    med, worst, best = summary("stx")
    print()
    print(f"Retiming {len(rows)} paths of {WAYPOINTS} smooth random waypoints, {DOF} joints; "
          f"limits 2 rad/s (wrists 4), 5 rad/s^2, 50 rad/s^3")
    print("                                     duration / toppra's     limits kept   "
          "max deviation   compute per path")
    print("                                      median   worst  best                 "
          "  (rad)          median  worst")
    secs = [r["seconds"] for r in rows]
    print(f"  stx retime (jerk-limited)          {med:7.3f} {worst:7.3f} {best:5.3f}   "
          f"{sum(r['ok'] for r in rows):2d} of {len(rows)}     "
          f"{max(r['deviation'] for r in rows):9.1e}      {statistics.median(secs):6.3f} "
          f"{max(secs):6.3f} s   (targets: <= 1.15, all, <= 1e-3, <= 0.5 s)")
    tsecs = [r["toppra_seconds"] for r in rows]
    jerks = [r["toppra_jerk"] for r in rows]
    print(f"  toppra (velocity + acceleration)     1.000   1.000 1.000   jerk kept 0 of {len(rows)}"
          f"  (on the path)   {statistics.median(tsecs):6.3f} {max(tsecs):6.3f} s")
    print(f"     its jerk / limit (1 kHz finite differences): "
          f"median {statistics.median(jerks):.1f}x, "
          f"range {min(jerks):.1f}x to {max(jerks):.1f}x; velocity/acceleration up to "
          f"{max(r['toppra_va'] for r in rows):.4f} of the limits")
    med_s, worst_s, best_s = summary("stops")
    print(f"  stop at every waypoint (Ruckig)    {med_s:7.3f} {worst_s:7.3f} {best_s:5.3f}   "
          f"(straight segments, corners at rest)")
    med_h, worst_h, best_h = summary("heuristic")
    print(f"  Ruckig, heuristic waypoint speeds  {med_h:7.3f} {worst_h:7.3f} {best_h:5.3f}   "
          f"off the path by up to {max(r['heuristic_dev'] for r in rows):.3f} rad")
    fj = max(r["fractions"][2] for r in rows)
    print(f"  stx uses at most {100 * max(r['fractions'][0] for r in rows):.2f} % of a velocity, "
          f"{100 * max(r['fractions'][1] for r in rows):.2f} % of an acceleration and "
          f"{100 * fj:.2f} % of a jerk limit (1 kHz samples, jerk by finite differences)")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 20)
