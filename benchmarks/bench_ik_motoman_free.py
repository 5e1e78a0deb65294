"""HP3JC position-only IK (``orientation="free"``): speed and continuity (issue 6, req. 1-2).

Targets: at least 20,000 frames/s for the whole path of a 4,840-frame clip; no
joint step above 0.05 rad between frames wherever the path allows it; every
forced discontinuity reported; position error <= 0.01 mm on reached frames.

Data: ../shared/data/cmu/13_17.amc (40 s, 4,840 frames at 120 Hz) with 13.asf,
human -> motoman through the registration chain (human -> baxter -> motoman),
as the transfer builds its target path; also the same clip after
``--fit-workspace`` (the path a fitted transfer solves) and the other CMU clips
(continuity only).

stx: :func:`stx.adapters.motoman.ik.solve_path` (B chosen for the whole path by
dynamic programming, smoothed, closed form) and the whole controller call
``MotomanController.ik`` (plus the reach report). Peer, in the same run on the
same points: the free policy stx had before this change (main at 61a58eb), a
per-frame choice: the best-margin tool pitch per frame on one arm branch,
Gaussian-smoothed, then the closed-form branch chosen per frame for those poses
(``solve_poses``). Its code is reproduced below (``old_free``).

Figures per method: frames/s (median of 5), largest joint step, frames with a
step above 0.05 and 0.1 rad, reported events (stx: re-seeds and S turns; the
peer reports none, so its steps above 0.5 rad are counted as unreported jumps),
frames reached, largest position error on reached frames, smallest joint-limit
margin (fraction of the range) on reached frames. "forced > 0.05" counts the
frames where no pair of planar-wrist configurations can step less than 0.05 rad
(2 degree pitch grid; a per-frame bound).

Run: python benchmarks/bench_ik_motoman_free.py [--quick]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _timing import median_seconds  # noqa: E402

from stx.adapters.motoman import MotomanHP3JC  # noqa: E402
from stx.adapters.motoman.closed_form import (HP3JCGeometry, planar_wrist_solutions,  # noqa: E402
                                              within_limits)
from stx.adapters.motoman.controller import MotomanController  # noqa: E402
from stx.adapters.motoman.ik import solve_path, solve_poses  # noqa: E402

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "cmu"
CLIPS = ["13_17", "13_29", "14_10", "14_20", "124_01", "07_05"]


# -- the peer: main's free policy before this change (adapters/motoman/orientation.py) --------
def _margins(geom, q):
    out = None
    for j in (0, 1, 2, 4):
        v = q[..., j]
        m = np.minimum(v - geom.lower[j], geom.upper[j] - v) / (geom.upper[j] - geom.lower[j])
        out = m if out is None else np.minimum(out, m)
    return out


def old_free_pitch_q(geom, t, positions, pitches=48, smoothing=0.25):
    from scipy.ndimage import gaussian_filter1d

    n = positions.shape[0]
    grid = np.linspace(-np.pi, np.pi, pitches, endpoint=False)
    sub = positions[::max(1, n // 256)]
    q_sub, reach_sub = planar_wrist_solutions(geom, sub, np.broadcast_to(grid, (len(sub), pitches)))
    best_sub = np.where(reach_sub, _margins(geom, q_sub), -1.0).max(axis=1)
    served = (best_sub >= 0).sum(axis=0)
    arm = int(np.argmax(served * (len(sub) + 1.0) + best_sub.clip(0).sum(axis=0)))
    q, reach = planar_wrist_solutions(geom, positions, np.broadcast_to(grid, (n, pitches)), (arm,))
    s = np.where(reach[:, :, 0], _margins(geom, q[:, :, 0]), -1.0)
    dt = float(np.median(np.diff(t))) if n > 1 else 1.0
    sigma = smoothing / dt if dt > 0 else 0.0
    smooth = gaussian_filter1d(s, sigma, axis=0, mode="nearest") if sigma > 0.5 and n > 1 else s
    raw_idx = np.argmax(s, axis=1)
    pitch = np.unwrap(grid[np.argmax(smooth, axis=1)])
    if sigma > 0.5 and n > 1:
        pitch = gaussian_filter1d(pitch, sigma, mode="nearest")
    qs, rs = planar_wrist_solutions(geom, positions, pitch[:, None], (arm,))
    good = rs[:, 0, 0] & (_margins(geom, qs[:, 0, 0]) >= 0)
    pitch = np.where(good, pitch, grid[raw_idx])
    qs, _ = planar_wrist_solutions(geom, positions, pitch[:, None], (arm,))
    q_out = qs[:, 0, 0]
    lost = s.max(axis=1) < 0
    if lost.any():
        q_all, r_all = planar_wrist_solutions(geom, positions[lost],
                                              np.broadcast_to(grid, (int(lost.sum()), pitches)))
        flat = np.where(r_all, _margins(geom, q_all), -1.0).reshape(int(lost.sum()), -1)
        k = np.argmax(flat, axis=1)
        q_out[lost] = q_all.reshape(int(lost.sum()), -1, 6)[np.arange(k.size), k]
    return q_out


def old_free(robot, path):
    geom = HP3JCGeometry(robot)
    rotations = robot.fk(old_free_pitch_q(geom, path.t, path.positions))[:, :3, :3]
    return solve_poses(robot, path.positions, rotations, t=path.t, orientation="free")
# ----------------------------------------------------------------------------------------------


def least_steps(geom, points, frames, pitches=180):
    grid = np.linspace(-np.pi, np.pi, pitches, endpoint=False)
    need = np.unique(np.concatenate([frames - 1, frames]))
    q, reach = planar_wrist_solutions(geom, points[need], np.broadcast_to(grid, (len(need), pitches)))
    ok = reach & within_limits(geom, q, periodic=())
    family = {int(f): q[i][ok[i]] for i, f in enumerate(need)}
    out = []
    for f in frames:
        a, b = family[int(f) - 1], family[int(f)]
        out.append(np.abs(a[:, None] - b[None]).max(axis=2).min() if len(a) and len(b) else np.inf)
    return np.array(out)


def figures(robot, result, path, bound=True) -> dict:
    q, valid = result.q, result.valid
    steps = np.abs(np.diff(q, axis=0)).max(axis=1)
    both = valid[1:] & valid[:-1]
    lim = robot.limits
    margin = (np.minimum(q - lim.lower, lim.upper - q) / (lim.upper - lim.lower)).min(axis=1)
    events = list(result.jumps)
    out = {"max step": float(steps.max()), "> 0.05": int((steps > 0.05).sum()),
           "> 0.1": int((steps > 0.1).sum()),
           "reseeds": sum(e.get("kind") == "reseed" for e in events),
           "S turns": sum(e.get("kind") == "s_axis" for e in events),
           "unreported > 0.5": int(len(set(np.nonzero(steps > 0.5)[0] + 1)
                                       - {e["frame"] for e in events})),
           "reached": f"{valid.mean():.4f}",
           "max error (m)": float(result.position_error[valid].max()) if valid.any() else None,
           "min margin": float(margin[valid].min()) if valid.any() else None}
    if bound:
        big = np.nonzero((steps > 0.05) & both)[0] + 1
        lb = least_steps(HP3JCGeometry(robot), path.positions, big) if big.size else np.zeros(0)
        out["forced > 0.05"] = int((lb > 0.05).sum())
        out["step / least (max)"] = float((steps[big - 1] / lb).max()) if big.size else 0.0
    return out


def show(title, rows):
    print(f"\n{title}")
    keys = list(next(iter(rows.values())).keys())
    print(f"  {'':22s}" + "".join(f"{k:>19s}" for k in keys))
    for name, row in rows.items():
        cells = []
        for k in keys:
            v = row[k]
            cells.append(f"{v:>19.3g}" if isinstance(v, float) else f"{str(v):>19s}")
        print(f"  {name:22s}" + "".join(cells))


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="13_17 only, 3 repeats")
    args = parser.parse_args()
    repeats = 3 if args.quick else 5
    from stx.adapters.motoman.reach import fit_workspace
    from stx.plugins.transfer import Transfer

    robot = MotomanHP3JC()
    controller = MotomanController(robot)
    transfer = Transfer(store=tempfile.mkdtemp(prefix="stx_bench_"))
    source2robot, _ = transfer.chain(transfer.registry.platform("human"),
                                     transfer.registry.platform("motoman"))

    def load(clip):
        rec = transfer.load(DATA / f"{clip}.amc", asf=DATA / f"{clip.split('_')[0]}.asf")
        return rec.path

    source = load("13_17")
    path = source.transformed(source2robot, "motoman")
    n = len(path)
    print(f"13_17 through human -> baxter -> motoman: {n} frames, {path.duration:.1f} s")
    speed = {
        "stx solve_path": median_seconds(lambda: solve_path(robot, path, "free"), repeats),
        "stx controller.ik": median_seconds(
            lambda: controller.ik(path, "free", allow_unreachable=True), repeats),
        "peer (old per-frame)": median_seconds(lambda: old_free(robot, path), repeats),
    }
    print(f"\nframes/s (median of {repeats}, whole path; target >= 20,000)")
    for name, seconds in speed.items():
        print(f"  {name:22s} {n / seconds:>10,.0f}   ({seconds * 1000:.0f} ms)")
    show("continuity on 13_17 (registered)",
         {"stx free": figures(robot, solve_path(robot, path, "free"), path),
          "peer (old per-frame)": figures(robot, old_free(robot, path), path)})
    adjusted, fit = fit_workspace(robot, source, source2robot, orientation="free")
    fitted = source.transformed(adjusted, "motoman")
    print(f"\n13_17 with --fit-workspace: {fit.message()}")
    show("continuity on 13_17 (fitted)",
         {"stx free": figures(robot, solve_path(robot, fitted, "free"), fitted),
          "peer (old per-frame)": figures(robot, old_free(robot, fitted), fitted)})
    if args.quick:
        return
    rows = {}
    for clip in CLIPS:
        p = load(clip).transformed(source2robot, "motoman")
        rows[f"{clip} stx"] = figures(robot, solve_path(robot, p, "free"), p, bound=False)
        rows[f"{clip} peer"] = figures(robot, old_free(robot, p), p, bound=False)
    show("continuity on every CMU clip (registered)", rows)


if __name__ == "__main__":
    main()
