"""DMP fit error and goal generalisation: stx against pydmps and movement_primitives.

Run: ``.venv/bin/python benchmarks/bench_dmp.py`` (the peers are optional:
``pip install pydmps movement_primitives pytransform3d``; missing ones are
reported, not faked).

Demonstration: 1,000 samples over 2 s of a minimum-jerk reach that moves
300 mm in x, 150 mm in y (with a 50 mm bow) and only 20 mm net in z (with an
80 mm arch on the way). 50 kernels for every library.

1. Fit error: RMS and maximum distance between the reproduction (same start
   and goal) and the demonstration, mm. Target: stx <= movement_primitives.
2. Goal change: the z goal moves 100 mm further, so the axis that moved
   20 mm must move 120 mm. Swing = the largest distance between the new
   path and the *straight-line-scaled* demonstration, i.e. the demonstration
   with the goal shift added in proportion to its progress along the
   start-goal line, ``p(t) + (g' - g) u(t)``, ``u = (p - x0).(g - x0) / |g - x0|^2``.
   Smaller is better: the shape is kept and only stretched towards the goal.
"""

from __future__ import annotations

import importlib.util
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from stx.core.dictionary.dmp import DMP  # noqa: E402

N_SAMPLES, DURATION, N_KERNELS = 1000, 2.0, 50
GOAL_SHIFT = np.array([0.0, 0.0, 0.100])


def demonstration():
    t = np.linspace(0.0, DURATION, N_SAMPLES)
    s = t / DURATION
    mj = 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5
    y = np.stack([0.30 * mj, 0.15 * mj + 0.05 * np.sin(np.pi * mj),
                  0.02 * mj + 0.08 * np.sin(np.pi * mj)], axis=1)
    return t, y


def straight_line_scaled(y, new_goal):
    start, goal = y[0], y[-1]
    chord = goal - start
    progress = (y - start) @ chord / (chord @ chord)
    return y + np.outer(progress, new_goal - goal)


def stx_runs(t, y, new_goal, scaling):
    dmp = DMP(N_KERNELS, scaling=scaling).fit(t, y)
    return dmp.rollout(t), dmp.rollout(t, goal=new_goal)


def pydmps_runs(t, y, new_goal):
    import pydmps.dmp_discrete

    def make():
        dmp = pydmps.dmp_discrete.DMPs_discrete(n_dmps=3, n_bfs=N_KERNELS, dt=1.0 / N_SAMPLES)
        dmp.imitate_path(y_des=y.T.copy())
        return dmp

    dmp = make()
    same, _, _ = dmp.rollout()
    dmp = make()
    dmp.goal = new_goal.copy()
    dmp.reset_state()
    moved, _, _ = dmp.rollout()
    return _on(t, np.linspace(0, DURATION, len(same)), same), \
        _on(t, np.linspace(0, DURATION, len(moved)), moved)


def movement_primitives_runs(t, y, new_goal):
    from movement_primitives.dmp import DMP as MPDMP

    def make():
        dmp = MPDMP(n_dims=3, execution_time=DURATION, dt=t[1] - t[0], n_weights_per_dim=N_KERNELS)
        dmp.imitate(t, y)
        return dmp

    dmp = make()
    ts, same = dmp.open_loop()
    dmp = make()
    dmp.configure(start_y=y[0], goal_y=new_goal)
    tm, moved = dmp.open_loop()
    return _on(t, ts, same), _on(t, tm, moved)


def _on(t, ts, values):
    """Values resampled onto the demonstration's times."""
    return np.stack([np.interp(t, ts, values[:, k]) for k in range(values.shape[1])], axis=1)


def report(name, t, y, runs):
    same, moved = runs
    fit = np.linalg.norm(same - y, axis=1)
    new_goal = y[-1] + GOAL_SHIFT
    swing = np.linalg.norm(moved - straight_line_scaled(y, new_goal), axis=1)
    goal_error = np.linalg.norm(moved[-1] - new_goal)
    print(f"{name:<28} {1000 * np.sqrt(np.mean(fit ** 2)):>9.3f} {1000 * fit.max():>9.3f} "
          f"{1000 * swing.max():>10.1f} {1000 * goal_error:>10.1f}")
    return 1000 * np.sqrt(np.mean(fit ** 2)), 1000 * fit.max(), 1000 * swing.max()


def main():
    t, y = demonstration()
    new_goal = y[-1] + GOAL_SHIFT
    print(f"demonstration: {N_SAMPLES} samples, {DURATION:g} s, {N_KERNELS} kernels; "
          f"net motion {np.round(1000 * (y[-1] - y[0])).tolist()} mm; goal moved by "
          f"{np.round(1000 * GOAL_SHIFT).tolist()} mm")
    print(f"{'library':<28} {'fit rms':>9} {'fit max':>9} {'swing max':>10} {'goal err':>10}   (mm)")
    results = {}
    start = time.perf_counter()
    results["stx"] = report("stx (similarity scaling)", t, y, stx_runs(t, y, new_goal, "similarity"))
    elapsed = time.perf_counter() - start
    results["stx-axis"] = report("stx (axis scaling, eq 3.37)", t, y,
                                 stx_runs(t, y, new_goal, "axis"))
    for name, module, runner in (("pydmps", "pydmps", pydmps_runs),
                                 ("movement_primitives", "movement_primitives",
                                  movement_primitives_runs)):
        if importlib.util.find_spec(module) is None:
            print(f"{name:<28} not installed here (issue figures: swing 434 mm for pydmps, "
                  f"99 mm and fit 0.59 mm for movement_primitives)")
            continue
        try:
            results[name] = report(name, t, y, runner(t, y, new_goal))
        except Exception as exc:  # a peer that fails is reported, not hidden
            print(f"{name:<28} failed: {type(exc).__name__}: {exc}")
    print(f"stx fit + two rollouts: {elapsed:.2f} s")
    if "movement_primitives" in results:
        ok = results["stx"][0] <= results["movement_primitives"][0]
        print(f"target fit rms <= movement_primitives: {'met' if ok else 'NOT met'} "
              f"({results['stx'][0]:.3f} vs {results['movement_primitives'][0]:.3f} mm)")
    for peer in ("pydmps", "movement_primitives"):
        if peer in results:
            print(f"swing: stx {results['stx'][2]:.1f} mm vs {peer} {results[peer][2]:.1f} mm")


if __name__ == "__main__":
    main()
