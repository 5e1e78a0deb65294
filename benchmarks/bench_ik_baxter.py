"""Baxter IK along a path (issue 7, requirement 1): stx against CasADi + IPOPT frame by frame.

Targets: at least 5,000 frames/s, position error at most 0.01 mm, no joint
step above 0.05 rad between consecutive frames. The peer, in the same run,
is the same frame problem (tool point as an equality constraint, joint
limits less stx's 0.02 rad margin as bounds, the same secondary objective:
near the previous frame, away from the limits, elbow swivel near the
human's) solved by IPOPT
(CasADi's nlpsol, built once with parameters) frame by frame, warm-started
from the previous frame, as peers do.

The path is a human-like reaching motion in Baxter's workspace: 24 reaches
between reachable targets in front of the right arm, each with a
minimum-jerk profile (Flash and Hogan 1985) and a slight curve, sampled at
120 Hz like CMU motion capture (about 5,000 frames). A human arm (shoulder
at Baxter's s1 joint, wrist on the path, upper arm 0.46 m and forearm 0.50 m:
a human arm scaled by the registration to Baxter's reach) swings its elbow
smoothly out and in between reaches (swivel -11 to +46 degrees from hanging
down); its shoulder/elbow/wrist landmarks carry that swivel angle to the IK.
Swivel errors are in the convention of stx.adapters.baxter.swivel (each arm
from its rest plane, outward positive), over the frames where the human
swivel is defined (elbow weight >= 0.5).

Then real motion capture: the CMU clips in ../shared/data/cmu (read by
stx's AMC reader, the right arm's hand path with shoulder/elbow/wrist
landmarks, 120 Hz), mapped into Baxter's frame by a hand-chosen similarity
(the human frame's y-up turned to Baxter's z-up, the shoulder onto Baxter's
s1 joint, scaled to 95 % of Baxter's reach) standing in for the
registration. Real hands move fast (boxing 13_17 reaches 8 m/s after
scaling, 70 mm per frame), so the joint step there is reported with the
target's own largest step per frame; the 0.05 rad target is for the smooth
path above.

Run: python benchmarks/bench_ik_baxter.py [--quick]
"""

import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _timing import median_seconds  # noqa: E402

from stx.adapters.baxter import BaxterRightArm  # noqa: E402
from stx.adapters.baxter import ik as ik_module  # noqa: E402
from stx.adapters.baxter.ik import BaxterIK, ramped  # noqa: E402
from stx.adapters.baxter.swivel import (arm_points, human_elbow, human_swivel, robot_swivel,  # noqa: E402
                                        swivel_confidence, wrap)
from stx.core import CartesianPath  # noqa: E402

RATE = 120.0
SHARED = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "cmu"
CLIPS = ("14_10", "13_17", "07_05", "13_29")
HUMAN2BAXTER = np.array([[0, 0, 1.0], [1, 0, 0], [0, 1, 0]])  # human x left, y up, z forward
UPPER_ARM, FOREARM = 0.46, 0.50


def min_jerk(tau):
    return 10 * tau ** 3 - 15 * tau ** 4 + 6 * tau ** 5


def reach(a, b, duration):
    """A minimum-jerk reach from a to b (3,) with a slight sideways curve, at RATE."""
    tau = np.arange(int(duration * RATE)) / (duration * RATE)
    s = min_jerk(tau)[:, None]
    bend = np.cross(b - a, [0, 0, 1.0])
    bend = 0.1 * bend / max(np.linalg.norm(bend), 1e-9) * np.linalg.norm(b - a)
    return a + s * (b - a) + np.sin(np.pi * s) * bend, min_jerk(tau)


def reaching_path(arm, reaches=24, seed=7) -> CartesianPath:
    rng = np.random.default_rng(seed)
    ik = BaxterIK(arm)
    shoulder = arm_points(arm, arm.home)[0][0]
    current, psi_now = arm.tool_positions(arm.home), 0.0
    pos, psi = [], []
    while len(pos) < reaches:
        # a reachable goal: the tool point of a random configuration near the neutral pose
        q = np.asarray(arm.home) + rng.uniform(-0.6, 0.6, 7) * [1, 0.6, 1, 0.8, 1, 0.6, 1]
        goal = arm.tool_positions(np.clip(q, arm.limits.lower + 0.1, arm.limits.upper - 0.1))
        segment, s = reach(current, goal, rng.uniform(1.2, 2.2))
        probe = CartesianPath(np.arange(len(segment)) / RATE, segment, frame="baxter")
        if ik.solve(probe, allow_unreachable=True)[1]["unreachable_count"]:
            continue  # the straight-ish line leaves the workspace: pick another goal
        psi_goal = rng.uniform(-0.2, 0.8)  # how far out the human's elbow swings on this reach
        pos.append(segment)
        psi.append(psi_now + s * (psi_goal - psi_now))
        current, psi_now = goal, psi_goal
    pos, psi = np.vstack(pos), np.concatenate(psi)
    t = np.arange(len(pos)) / RATE
    shoulders = np.tile(shoulder, (len(pos), 1))
    elbows = human_elbow(shoulders, pos, psi, UPPER_ARM, FOREARM)
    assert np.allclose(wrap(human_swivel(shoulders, elbows, pos) - psi), 0, atol=1e-9)
    return CartesianPath(t, pos, None, "baxter", {"shoulder": shoulders, "elbow": elbows, "wrist": pos})


def ipopt_frame_by_frame(ik, path):
    """The peer: the same frame problem, IPOPT per frame, warm-started from the previous frame."""
    cols, oriented, _ = ik.targets(path)
    nlp = ik.model.build_nlp(oriented, "secondary", {"ipopt.tol": 1e-8})  # IPOPT's default
    lower, upper = ik.model.lower, ik.model.upper  # the working range (limits less the margin)
    q_prev = ik.solve(path.replace(t=path.t[:1], positions=path.positions[:1],
                                   landmarks={k: v[:1] for k, v in path.landmarks.items()}))[0].positions[0]
    out = np.empty((len(path), 7))
    for i in range(len(path)):
        sol = nlp(x0=q_prev, p=np.concatenate([cols[:, i], q_prev]), lbx=lower, ubx=upper, lbg=0, ubg=0)
        q_prev = np.clip(np.asarray(sol["x"]).ravel(), lower, upper)
        out[i] = q_prev
    return out


def figures(arm, path, q):
    err = np.linalg.norm(arm.tool_positions(q) - path.positions, axis=1)
    pts = (path.landmarks["shoulder"], path.landmarks["elbow"], path.landmarks["wrist"])
    defined = ramped(swivel_confidence(*pts), path.t) >= 0.5
    sw = np.abs(wrap(robot_swivel(arm, q) - human_swivel(*pts)))[defined]
    margin = np.minimum(q - arm.limits.lower, arm.limits.upper - q).min()
    return {"pos_mm": 1000 * err.max(), "step": np.abs(np.diff(q, axis=0)).max(),
            "margin": margin, "defined": defined.mean(),
            "sw_rms": np.degrees(np.sqrt(np.mean(sw ** 2))) if sw.size else np.nan,
            "sw_max": np.degrees(sw.max()) if sw.size else np.nan}


def cmu_paths(arm, clips):
    """(name, path in Baxter's frame) of each CMU clip found in ../shared/data/cmu."""
    from stx.core import Sim3
    from stx.plugins.registry import load_registry

    reg = load_registry(autoload=False)
    shoulder = arm_points(arm, arm.home)[0][0]
    for clip in clips:
        f = SHARED / f"{clip}.amc"
        if not f.is_file():
            continue
        path = reg.reader_for(f).read(f).path
        marks = path.landmarks
        reach = np.linalg.norm(path.positions - marks["shoulder"], axis=1).max()
        scale = 0.95 * 0.97 / reach  # Baxter reaches about 0.97 m from s1 to the hand frame
        shift = shoulder - scale * HUMAN2BAXTER @ marks["shoulder"][0]
        yield clip, path.transformed(Sim3(scale, HUMAN2BAXTER, shift), "baxter")


def real_motion(arm, ik, quick):
    print("Real motion capture (CMU, right hand, elbow follows the human; stx only; err over "
          "reachable frames):")
    print(f"  {'clip':6}{'frames':>8}{'frames/s':>10}{'err (mm)':>10}{'step (rad)':>11}"
          f"{'target step (mm)':>18}{'margin':>8}{'swivel RMS/max (deg)':>22}{'(defined)':>10}"
          f"{'unreachable':>13}")
    for clip, path in cmu_paths(arm, CLIPS[:1] if quick else CLIPS):
        seconds = median_seconds(lambda: ik.solve(path, allow_unreachable=True), repeats=3)
        traj, report = ik.solve(path, allow_unreachable=True)
        f = figures(arm, path, traj.positions)
        target_step = 1000 * np.linalg.norm(np.diff(path.positions, axis=0), axis=1).max()
        print(f"  {clip:6}{len(path):>8}{len(path) / seconds:>10,.0f}"
              f"{1000 * report['max_position_error']:>10.1e}"
              f"{f['step']:>11.3f}{target_step:>18.1f}{f['margin']:>8.2f}"
              f"{f['sw_rms']:>12.1f} / {f['sw_max']:<7.1f}{100 * f['defined']:>8.0f} %"
              f"{report['unreachable_count']:>11}{1000 * report['worst_distance']:>12.1f}")


def main(quick=False):
    arm = BaxterRightArm()
    path = reaching_path(arm, reaches=6 if quick else 24)
    n = len(path)
    ik_module._MODELS.clear()  # time the first call with nothing built yet
    start = time.perf_counter()
    ik = BaxterIK(arm)
    _, report = ik.solve(path)
    cold = time.perf_counter() - start
    t_stx = median_seconds(lambda: ik.solve(path), repeats=3 if quick else 7)
    q_stx = ik.solve(path)[0].positions
    runs = []
    for _ in range(1 if quick else 3):
        t0 = time.perf_counter()
        q_ipopt = ipopt_frame_by_frame(ik, path)
        runs.append(time.perf_counter() - t0)
    t_ipopt = statistics.median(runs)
    a, b = figures(arm, path, q_stx), figures(arm, path, q_ipopt)
    print(f"Baxter IK on a human-like reaching path: {n} frames at {RATE:.0f} Hz, "
          f"{path.duration:.1f} s, position task, elbow follows the human swivel")
    print(f"{'':32}{'stx (SQP, mapaccum)':>22}{'CasADi+IPOPT per frame':>26}")
    rows = [("frames/s (median)", f"{n / t_stx:,.0f}", f"{n / t_ipopt:,.0f}"),
            ("max position error (mm)", f"{a['pos_mm']:.2e}", f"{b['pos_mm']:.2e}"),
            ("largest joint step (rad)", f"{a['step']:.4f}", f"{b['step']:.4f}"),
            ("smallest limit margin (rad)", f"{a['margin']:.3f}", f"{b['margin']:.3f}"),
            ("swivel error vs human, RMS (deg)", f"{a['sw_rms']:.2f}", f"{b['sw_rms']:.2f}"),
            ("swivel error vs human, max (deg)", f"{a['sw_max']:.2f}", f"{b['sw_max']:.2f}")]
    for label, x, y in rows:
        print(f"  {label:30}{x:>22}{y:>26}")
    print(f"  stx speed-up x{t_ipopt / t_stx:.0f}; first call incl. building the CasADi functions: "
          f"{cold:.2f} s; frames refined {report['refined_frames']}, sent to IPOPT {report['ipopt_frames']}")
    print(f"  max |q_stx - q_ipopt| = {np.abs(q_stx - q_ipopt).max():.2e} rad over the path (same frame problem)")
    print("Targets: >= 5,000 frames/s, position error <= 0.01 mm, joint step <= 0.05 rad")
    real_motion(arm, ik, quick)


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
