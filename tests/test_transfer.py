"""stx transfer end to end (issue 6 req. 7-8, issue 7 req. 5): built-in demo, robot programs as sources."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from clihelpers import LEARN, assert_one_line_error, run, transfer_json as transfer
from stx.core import CartesianPath, Recording, UnreachableError
from stx.plugins.transfer import Transfer

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def home(tmp_path_factory):
    """One store of registrations and dictionaries for the whole module."""
    return tmp_path_factory.mktemp("stx_home")


@pytest.fixture(scope="module")
def demo_job(home, tmp_path_factory):
    out = tmp_path_factory.mktemp("jobs") / "DEMO.JBI"
    return transfer(home, "--from", "human", "--to", "motoman", "-o", out), out


def test_builtin_demo_becomes_a_verified_inform_job(demo_job, home):
    report, out = demo_job
    assert set(report) >= {"frames", "reachable_fraction", "time_scale", "max_deviation",
                           "rms_deviation", "transform", "outputs"}
    assert report["path"] == ["human", "baxter", "motoman"]
    assert report["frames"] == 900 and report["reachable_fraction"] == 1.0
    assert report["max_deviation"] < 2e-3 and report["rms_deviation"] <= report["max_deviation"]
    assert report["excursion"]["max"] <= report["max_deviation"]
    assert 0.0 <= report["excursion"]["t"] <= report["duration"]
    assert set(report["transform"]) == {"scale", "rotation", "translation"}
    assert report["outputs"] == [str(out)] and out.read_bytes().startswith(b"/JOB\r\n//NAME DEMO\r\n")
    verified = run("verify", out, "--to", "motoman", "--json")
    assert verified.exit_code == 0, verified.stderr
    assert json.loads(verified.stdout)["ok"]


def test_the_job_follows_the_registered_path(demo_job, home):
    """Independently: FK of the job read back against the demo mapped by the reported transform."""
    from stx.adapters.human.demo import builtin_demonstration
    from stx.core import Sim3
    from stx.plugins.registry import load_registry

    report, out = demo_job
    reg = load_registry()
    joints = reg.controller("motoman").read(out)
    tool = reg.platform("motoman").tool_positions(joints.positions)
    target = Sim3.from_dict(report["transform"]).apply(builtin_demonstration().path.positions)
    # start and end of the job are the path's (within the dictionary's and the job's tolerances)
    assert np.linalg.norm(tool[0] - target[0]) < 3e-3
    assert np.linalg.norm(tool[-1] - target[-1]) < 3e-3


def test_direct_transfer_skips_the_dictionary(home, tmp_path):
    report = transfer(home, "--to", "motoman", "--direct", "-o", tmp_path / "D.JBI")
    assert report["method"] == "direct" and "dictionary" not in report
    assert report["max_deviation"] < 2e-3


def test_goal_moves_the_skill_end_point(home, tmp_path, demo_job):
    from stx.core import Sim3
    from stx.plugins.registry import load_registry
    from stx.adapters.human.demo import builtin_demonstration

    base, _ = demo_job
    end = Sim3.from_dict(base["transform"]).apply(builtin_demonstration().path.positions[-1])
    goal = end + np.array([0.0, 0.04, 0.02])
    out = tmp_path / "GOAL.JBI"
    report = transfer(home, "--to", "motoman", "--goal", ",".join(map(str, goal)), "-o", out)
    reg = load_registry()
    q = reg.controller("motoman").read(out).positions
    assert np.linalg.norm(reg.platform("motoman").tool_positions(q[-1]) - goal) < 3e-3
    assert report["max_deviation"] < 2e-3


def test_an_inform_job_is_a_source_for_baxter(demo_job, home, tmp_path):
    _, job = demo_job
    out = tmp_path / "from_job.csv"
    report = transfer(home, job, "--from", "motoman", "--to", "baxter", "-o", out)
    assert report["path"] == ["motoman", "baxter"] and report["max_deviation"] < 2e-3
    assert out.read_text().startswith("time,left_s0,")
    verified = run("verify", out, "--to", "baxter", "--json")
    assert verified.exit_code == 0 and json.loads(verified.stdout)["ok"]


@pytest.mark.parametrize("options, named", [(["--fps", "30"], "--fps: it applies"),
                                            (["--raw", "--asf", "13.asf"],
                                             "--asf, --raw: they apply")])
def test_a_program_source_refuses_the_options_of_a_person_s_recording(demo_job, home, tmp_path,
                                                                       shared_data, options,
                                                                       named):
    """A program has its own time stamps and joints: --fps, --raw and --asf would be ignored
    silently, so they are refused, naming the file, before any work."""
    _, job = demo_job
    options = [str(shared_data / "cmu" / o) if o.endswith(".asf") else o for o in options]
    result = run("transfer", job, "--from", "motoman", "--to", "baxter", "-o",
                 tmp_path / "x.csv", *options, env={"STX_HOME": str(home)})
    assert_one_line_error(result, 2, f"{job}: a motoman program takes no {named} to "
                                     "recordings of a person")
    assert not (tmp_path / "x.csv").exists()


def test_a_source_program_its_own_robot_could_not_run_is_refused(demo_job, home, tmp_path):
    """A job whose point C00003 puts S far past its range (as a broken or hand-edited file
    would) is not a motion to transfer: one line naming the file, the sample and the joint,
    exit 2, nothing written. The untouched job transfers (the test above)."""
    _, job = demo_job
    lines = job.read_bytes().decode("ascii").split("\r\n")
    k = next(i for i, line in enumerate(lines) if line.startswith("C00003="))
    pulses = lines[k].split("=", 1)[1].split(",")
    lines[k] = "C00003=" + ",".join(["10000000", *pulses[1:]])
    broken = tmp_path / "DEMO.JBI"
    broken.write_bytes("\r\n".join(lines).encode("ascii"))
    out = tmp_path / "from_broken.csv"
    result = run("transfer", broken, "--from", "motoman", "--to", "baxter", "-o", out, *LEARN,
                 env={"STX_HOME": str(home)})
    assert_one_line_error(result, 2, str(broken))
    assert "sample 3 " in result.stderr and "joint 's'" in result.stderr
    assert "outside its range" in result.stderr and "1 of " in result.stderr
    assert not out.exists()


def test_a_clip_of_one_frame_is_refused_naming_the_file(home, tmp_path, shared_data):
    """07_05's header and first frame: inspectable, but no motion to transfer."""
    cmu = shared_data / "cmu"
    text = (cmu / "07_05.amc").read_bytes().decode("ascii")
    one = tmp_path / "one.amc"
    one.write_bytes(text[:text.index("\n2\r\n") + 1].encode("ascii"))
    assert run("inspect", one, "--asf", cmu / "07.asf").exit_code == 0
    result = run("transfer", one, "--asf", cmu / "07.asf", "--to", "motoman", "-o",
                 tmp_path / "ONE.JBI", *LEARN, env={"STX_HOME": str(home)})
    assert_one_line_error(result, 2, f"{one}: 1 frame: a motion to transfer needs at least 2")
    assert not (tmp_path / "ONE.JBI").exists()


def test_an_unreachable_path_fails_unless_fitted(home, tmp_path):
    demo = Transfer(store=home, dictionary_params={"n_trajectories": 1000}).load()
    far = demo.path.replace(positions=demo.path.positions * 3.0, orientations=None, landmarks={})
    rec = Recording("human", far, None, "far.amc", {})
    t = Transfer(store=home, dictionary_params={"n_trajectories": 1000})
    with pytest.raises(UnreachableError, match="out of the arm's reach"):
        t.run(rec, "motoman", tmp_path / "FAR.JBI", orientation="free")
    assert not (tmp_path / "FAR.JBI").exists()
    fitted = t.run(rec, "motoman", tmp_path / "FAR.JBI", orientation="free", fit_workspace=True)
    assert fitted.report["reachable_fraction"] < 1.0
    assert "fit_workspace" in fitted.report and fitted.report["max_deviation"] < 2e-3
    fit = fitted.report["fit_workspace"]
    assert fit["scale_factor"] <= 1.0 and (fit["scale_factor"] < 1.0 or np.linalg.norm(fit["shift"]) > 0)
    # the transform reported is the adjusted one, the one the job follows
    assert fitted.report["transform"] == fit["transform"]


def test_cli_unreachable_is_one_line_exit_1(home, tmp_path):
    result = run("transfer", "--to", "motoman", "--orientation", "source", "--goal", "3,0,0",
                 *LEARN, "-o", tmp_path / "X.JBI", env={"STX_HOME": str(home)})
    assert_one_line_error(result, 1, "out of the arm's reach")


def test_example_script_chains_human_baxter_motoman(home, tmp_path):
    env = {**os.environ, "STX_HOME": str(home)}
    out = subprocess.run([sys.executable, str(REPO / "examples" / "chain_robots.py"),
                          "--out", str(tmp_path), *LEARN], capture_output=True, text=True, env=env)
    assert out.returncode == 0, out.stderr
    assert "human -> baxter" in out.stdout and "baxter -> motoman" in out.stdout
    assert (tmp_path / "demo_baxter.csv").is_file() and (tmp_path / "DEMO.JBI").is_file()
    floor = subprocess.run([sys.executable, str(REPO / "examples" / "chain_robots.py"),
                            "--out", str(tmp_path), *LEARN, "--floor", "0.05"],
                           capture_output=True, text=True, env=env)
    assert floor.returncode == 0, floor.stderr
    verified = run("verify", tmp_path / "DEMO.JBI", "--to", "motoman", "--cell", "z>=0.05")
    assert verified.exit_code == 0, verified.stdout
    missing = subprocess.run([sys.executable, str(REPO / "examples" / "chain_robots.py"),
                              str(tmp_path / "no_such.amc")], capture_output=True, text=True,
                             env=env)
    assert missing.returncode == 2 and "Traceback" not in missing.stderr
    assert missing.stderr.strip().splitlines() == [f"Error: {tmp_path / 'no_such.amc'}: no such "
                                                   "file"]


def test_the_job_keeps_the_demonstration_pace(demo_job):
    """The demo is within the HP3JC's limits: the job follows its timing (not faster,
    and slower only by the start and stop from rest)."""
    report, _ = demo_job
    assert 1.0 <= report["time_scale"] <= 1.1


def test_human_to_baxter_playback_csv_and_trajectory_json(home, tmp_path):
    """Issue 7 req. 2, 3, 5: retimed at 100 Hz within Baxter's limits, both files, verified."""
    out = tmp_path / "demo.csv"
    report = transfer(home, "--from", "human", "--to", "baxter", "-o", out)
    assert report["path"] == ["human", "baxter"] and report["reachable_fraction"] == 1.0
    assert set(report) >= {"frames", "time_scale", "max_deviation", "rms_deviation",
                           "transform", "outputs"}
    assert report["max_deviation"] < 2e-3 and report["time_scale"] >= 1.0
    lines = out.read_text().splitlines()
    header = lines[0].split(",")
    assert header[0] == "time" and header[1:9] == [f"left_{j}" for j in
                                                   ("s0", "s1", "e0", "e1", "w0", "w1", "w2",
                                                    "gripper")]
    rows = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    assert np.allclose(np.diff(rows[:, 0]), 0.01)                  # 100 Hz
    assert np.ptp(rows[:, 1:9], axis=0).max() == 0.0               # the left arm holds
    right = rows[:, 9:16]
    from stx.plugins.registry import load_registry

    limits = load_registry().platform("baxter").limits
    speeds = np.abs(np.diff(right, axis=0)) / 0.01
    assert (speeds <= limits.velocity * (1 + 1e-6)).all()
    verified = run("verify", out, "--to", "baxter", "--json")
    assert verified.exit_code == 0 and json.loads(verified.stdout)["ok"]
    # the same motion as a ROS JointTrajectory-shaped JSON
    js = tmp_path / "demo.json"
    transfer(home, "--from", "human", "--to", "baxter", "-o", js)
    msg = json.loads(js.read_text())
    assert msg["joint_names"] == [f"right_{j}" for j in ("s0", "s1", "e0", "e1", "w0", "w1", "w2")]
    point = msg["points"][1]
    assert set(point) >= {"positions", "velocities", "accelerations", "time_from_start"}
    # a Baxter playback file is a source too
    job = tmp_path / "FROMBAX.JBI"
    back = transfer(home, out, "--from", "baxter", "--to", "motoman", "-o", job)
    assert back["path"] == ["baxter", "motoman"] and back["max_deviation"] < 2e-3
    assert run("verify", job, "--to", "motoman").exit_code == 0


def test_baxter_keeps_its_joints_off_their_limits_so_the_motion_need_not_stop(
        home, tmp_path, shared_data, monkeypatch):
    """CMU 14_20 to Baxter: an IK that pins w1 and s0 at their limits for runs of frames leaves
    corners the retimer's spline would round past the limits, so the motion stopped at them
    (48 times); kept LIMIT_MARGIN inside, it never stops on the way and is faster."""
    import stx.adapters.baxter.ik as baxter_ik
    import stx.adapters.baxter.ik_model as baxter_model
    from stx.plugins.registry import load_registry

    cmu = shared_data / "cmu"
    args = [cmu / "14_20.amc", "--asf", cmu / "14.asf", "--to", "baxter", "--orientation",
            "free", "--direct"]
    registry = load_registry()
    baxter = registry.platform("baxter")

    def margin(path):
        q = registry.controller(baxter).read(path).positions
        return np.minimum(q - baxter.limits.lower, baxter.limits.upper - q).min()

    kept = transfer(home, *args, "-o", tmp_path / "kept.csv")
    assert kept["stops"] == 0 and kept["reachable_fraction"] == 1.0
    assert margin(tmp_path / "kept.csv") > 0.005  # the spline rounds the corners inside
    monkeypatch.setattr(baxter_model, "LIMIT_MARGIN", 0.0)
    monkeypatch.setattr(baxter_ik, "_MODELS", {})
    pinned = transfer(home, *args, "-o", tmp_path / "pinned.csv", "--plot", tmp_path / "p.png")
    assert (tmp_path / "p.png").read_bytes().startswith(b"\x89PNG")  # the rests marked on it
    assert pinned["stops"] > 20 and pinned["duration"] > 1.03 * kept["duration"]
    assert margin(tmp_path / "pinned.csv") < 1e-9
    # the reported stop times are where the program is at rest: joint speeds (central
    # differences of the 100 Hz rows) there below 1 % of the limits, a quarter mid-motion
    played = registry.controller(baxter).read(tmp_path / "pinned.csv")
    q, t = played.positions, played.t
    speed = np.zeros_like(q)
    speed[1:-1] = (q[2:] - q[:-2]) / (t[2:, None] - t[:-2, None])
    fraction = (np.abs(speed) / baxter.limits.velocity).max(axis=1)
    times = np.asarray(pinned["stop_times"])
    assert len(times) == pinned["stops"] and (np.diff(times) > 0).all()
    at = np.clip(np.round(times / 0.01).astype(int), 1, len(t) - 2)
    assert fraction[at].max() < 0.01 and np.median(fraction) > 0.1


def test_fit_workspace_on_baxter_shrinks_and_shifts_until_the_ik_reaches_every_frame(home, tmp_path):
    """Baxter has no workspace model of its own: the fit asks its IK (plugins/fit.py)."""
    reported = []
    t = Transfer(store=home, dictionary_params={"n_trajectories": 1000},
                 progress=lambda done, total, label: reported.append((label, done / total)))
    demo = t.load().path
    # every 6th frame (IK of out-of-reach frames is the slow case), 1.6 times as large
    far = CartesianPath(demo.t[::6], demo.positions[::6] * 1.6, None, demo.frame)
    rec = Recording("human", far, None, "far.amc", {})
    with pytest.raises(UnreachableError):
        t.run(rec, "baxter", tmp_path / "far.csv", direct=True, orientation="free")
    result = t.run(rec, "baxter", tmp_path / "far.csv", direct=True, orientation="free",
                   fit_workspace=True)
    fit = result.report["fit_workspace"]
    assert fit["before"]["unreachable"] > 0 and fit["after"]["unreachable"] == 0
    # the search shows how far it is, then the retimer
    fitting = [f for label, f in reported if label == "fitting the path into baxter's workspace"]
    assert fitting[0] == 0.0 and fitting[-1] == 1.0 and fitting == sorted(fitting)
    assert [label for label, _ in reported][-1] == "retiming for baxter"
    assert 0 < fit["scale_factor"] <= 1.0
    # only scale and translation changed: the rotation is the registration's
    s2t, _ = t.chain(t.source_platform(rec), t.registry.platform("baxter"))
    applied = result.transform
    assert np.allclose(applied.rotation, s2t.rotation)
    assert applied.scale == pytest.approx(s2t.scale * fit["scale_factor"])
    # independently: the written program's tool path follows the fitted target path
    q = t.registry.controller("baxter").read(tmp_path / "far.csv").positions
    tool = result.platform.tool_positions(q)
    target = applied.apply(far.positions)
    from stx.core.deviation import path_deviation

    assert path_deviation(target, tool).max() < 3e-3


def test_fit_workspace_sees_the_tool_orientations_the_ik_is_asked_for(home, tmp_path, shared_data):
    """07_05 (walking, its hand frame as the tool's): the fit checked the hand frame
    without the chain's tool offset, and the IK that followed, with it, still found
    a frame 1.7 mm out of reach."""
    clip = shared_data / "cmu" / "07_05.amc"
    out = tmp_path / "WALK.JBI"
    report = transfer(home, clip, "--to", "motoman", "--direct", "--fit-workspace", "-o", out)
    assert report["orientation"] == "source" and report["fit_workspace"]["after"]["unreachable"] == 0
    assert run("verify", out, "--to", "motoman").exit_code == 0


@pytest.mark.parametrize("target, output, message", [
    ("motoman", "0705.JBI", "job name '0705' is not valid on an NX100"),
    ("baxter", "walk.txt", "Baxter writes .csv or .json files, not '.txt'")])
def test_a_program_name_the_robot_refuses_fails_before_the_work(tmp_path, target, output, message):
    empty = tmp_path / "store"       # nothing cached: learning or registering would fill it
    result = run("transfer", "--to", target, "-o", tmp_path / output,
                 env={"STX_HOME": str(empty)})
    assert_one_line_error(result, contains=message)
    assert not any(empty.rglob("*")) and not any(tmp_path.glob(output.split(".")[0] + "*"))


def test_a_program_that_does_not_read_back_is_removed(tmp_path):
    """The read-back is the transfer's proof: a file it refuses is not left behind."""
    from stx.core.errors import InputError
    from stx.plugins.transfer import _read_back

    outputs = [tmp_path / "MAIN.JBI", tmp_path / "PART1.JBI"]
    for path in outputs:
        path.write_text("/JOB\n")

    class Refusing:          # a controller whose reader refuses what its writer wrote
        def read(self, path):
            raise InputError("header repeats a column", source=path, line=1)

    with pytest.raises(InputError) as caught:
        _read_back(Refusing(), outputs)
    assert str(caught.value) == (f"{outputs[0]}:1: the program written does not read back, so "
                                 f"it was removed: header repeats a column")
    assert not any(path.exists() for path in outputs)


def test_a_source_longer_than_an_hour_is_refused_before_any_work(tmp_path):
    """A 23 h program ran out of memory in the retimer; a motion over LONGEST_SOURCE is
    refused when it is loaded."""
    from stx.adapters.baxter.playback import COLUMNS
    from stx.core.errors import InputError
    from stx.plugins.registry import load_registry
    from stx.plugins.transfer import LONGEST_SOURCE

    neutral = {"s0": 0.0, "s1": -0.55, "e0": 0.0, "e1": 0.75, "w0": 0.0, "w1": 1.26, "w2": 0.0}
    row = [neutral.get(c.split("_", 1)[-1], 100.0) for c in COLUMNS[1:]]
    transfer = Transfer(load_registry(), store=tmp_path / "store")
    for end, ok in ((LONGEST_SOURCE, True), (LONGEST_SOURCE + 1.0, False)):
        program = tmp_path / "long.csv"
        program.write_text(",".join(COLUMNS) + "\n" + "\n".join(
            ",".join(str(v) for v in [t] + row) for t in (0.0, end / 2, end)) + "\n")
        if ok:
            assert transfer.load(program, platform="baxter").path.duration == LONGEST_SOURCE
        else:
            with pytest.raises(InputError) as caught:
                transfer.load(program, platform="baxter")
            assert str(caught.value) == (f"{program}: the motion lasts 3601 s; stx transfers at "
                                         f"most 3600 s (an hour) at once: split it")


def test_the_target_s_parameters_are_the_ones_its_program_is_for(demo_job, home, tmp_path):
    """--to-param tool_length=0.12: the job puts a 12 cm tool (not the default 4.5 cm) on
    the registered path; read back with the default tool, its tool point is elsewhere."""
    from stx.adapters.motoman import MotomanHP3JC
    from stx.adapters.motoman.inform_reader import read_trajectory

    default_report, default_out = demo_job
    out = tmp_path / "TOOL12.JBI"
    report = transfer(home, "--from", "human", "--to", "motoman", "--to-param",
                      "tool_length=0.12", "-o", out)
    assert report["reachable_fraction"] == 1.0 and report["max_deviation"] < 0.002
    long_tool, short_tool = MotomanHP3JC(tool_length=0.12), MotomanHP3JC()
    q = read_trajectory(out, long_tool).positions
    tips = {name: robot.tool_positions(q) for name, robot in (("long", long_tool),
                                                             ("short", short_tool))}
    # the flange is where it must be for the long tool: 7.5 cm further back along the tool
    np.testing.assert_allclose(np.linalg.norm(tips["long"] - tips["short"], axis=1), 0.075,
                               atol=1e-9)
    verify = run("verify", out, "--to", "motoman", "-p", "tool_length=0.12", "--json")
    assert verify.exit_code == 0 and json.loads(verify.stdout)["ok"]
    assert_one_line_error(run("transfer", "--to", "motoman", "--to-param", "tool_len=1",
                              "-o", tmp_path / "X.JBI"), 2,
                          "Invalid value for --to-param: platform 'motoman' has no parameter "
                          "'tool_len'")


def test_a_long_speed_scaled_motion_is_the_full_speed_one_slowed_down(monkeypatch):
    """retime_for at speed_scale f: a motion over SLOWED_BEYOND is the demonstration at f
    times its duration, retimed within the robot's own limits, on a clock 1/f times slower
    (13_17 at 0.01 took 8 min to retime within the scaled limits, 22 s this way); a shorter
    one is retimed within the scaled limits, as before."""
    import stx.core.retiming.scaled as scaled_module
    from stx.adapters.motoman import MotomanHP3JC
    from stx.core import JointTrajectory
    from stx.core.retiming.demonstration import retime_demonstration
    from stx.plugins.transfer import retime_for

    robot = MotomanHP3JC()
    t = np.linspace(0.0, 2.0, 241)
    q = np.outer(np.sin(np.pi * t / 2), [0.8, 0.4, -0.5, 1.0, 0.6, -1.2])
    joints = JointTrajectory(t, q, robot.joint_names)
    scaled = robot.limits.scaled(0.25)
    short, short_notes = retime_for(robot, joints, speed_scale=0.25)  # 9 s: under 600 s
    assert short_notes["duration"] == retime_demonstration(joints, scaled)[0].duration
    monkeypatch.setattr(scaled_module, "SLOWED_BEYOND", 5.0)
    slow, slow_notes = retime_for(robot, joints, speed_scale=0.25)
    fast, fast_notes = retime_for(robot, JointTrajectory(t / 4, q, robot.joint_names))
    assert slow_notes["duration"] == pytest.approx(4 * fast_notes["duration"], rel=1e-12)
    # the same positions 4 times later (both sampled at the controller's rate; each ends
    # on the first sample at or after its duration, at rest at the last waypoint)
    k = np.arange(len(fast.t) - 1)
    np.testing.assert_allclose(slow.positions[4 * k], fast.positions[k], atol=1e-12)
    np.testing.assert_allclose(slow.positions[-1], fast.positions[-1], atol=1e-12)
    for values, limit in ((slow.velocities, scaled.velocity),
                          (slow.accelerations, scaled.acceleration),
                          (np.diff(slow.positions, axis=0) * robot.controller_rate, scaled.velocity)):
        assert (np.abs(values) <= limit * (1 + 1e-6)).all()
    # a little longer than retimed within the scaled limits (coarser cycles), not shorter
    assert short_notes["duration"] < slow_notes["duration"] < 1.2 * short_notes["duration"]


def test_a_file_no_reader_claims_is_refused_naming_what_the_readers_read(tmp_path):
    path = tmp_path / "notes.csv"
    path.write_text("time,hand\n0,up\n")
    result = run("transfer", path, "--to", "motoman", "-o", tmp_path / "X.JBI")
    assert_one_line_error(result, 2, f"{path}: no reader of platform 'human' recognizes this "
                                     f"file's content; they read: amc (.amc); msrc12 (.csv)")
    assert "path-csv (.csv)" in result.stderr
    assert not (tmp_path / "X.JBI").exists()


def test_the_source_s_parameters_are_the_ones_its_program_is_read_with(demo_job, home, tmp_path):
    """--from-param tool_length=0.12: a job for a 12 cm tool, read as a source, has its
    tool path 7.5 cm beyond the default tool's, and its model carries the parameter on."""
    from stx.adapters.motoman import MotomanHP3JC
    from stx.plugins.registry import load_registry

    _, job = demo_job
    transfer_ = Transfer(load_registry(), store=home)
    plain = transfer_.load(job, "motoman")
    long_tool = transfer_.load(job, "motoman", model=MotomanHP3JC(tool_length=0.12))
    np.testing.assert_allclose(
        np.linalg.norm(long_tool.path.positions - plain.path.positions, axis=1), 0.075, atol=1e-9)
    assert transfer_.source_platform(long_tool).parameters["tool_length"] == 0.12
    report = transfer(home, job, "--from", "motoman", "--from-param", "tool_length=0.12",
                      "--to", "baxter", "-o", tmp_path / "long.csv")
    assert report["reachable_fraction"] == 1.0 and report["max_deviation"] < 0.002
    assert_one_line_error(run("transfer", job, "--from", "motoman", "--from-param", "tool=1",
                              "--to", "baxter", "-o", tmp_path / "x.csv"), 2,
                          "Invalid value for --from-param: platform 'motoman' has no parameter")


def test_a_hand_path_csv_is_a_source_of_the_human_arm(demo_job, home, tmp_path, shared_data):
    """What stx export writes (t,x,y,z in the human frame) is a source: the built-in
    demonstration's path as a CSV transfers (position only), and an exported AMC clip
    reads back as the clip's own hand path."""
    from stx.adapters.human.demo import builtin_demonstration
    from stx.core.dictionary.pathcsv import write_path_csv
    from stx.plugins.registry import load_registry

    demo = builtin_demonstration()
    csv_file = write_path_csv(demo.path, tmp_path / "demo_path.csv")
    loaded = Transfer(load_registry(), store=home).load(csv_file)
    assert loaded.platform == "human" and loaded.joints is None and loaded.path.orientations is None
    np.testing.assert_allclose(loaded.path.positions, demo.path.positions, atol=1e-6)  # 6 decimals
    report = transfer(home, csv_file, "--orientation", "free", "--to", "motoman",
                      "-o", tmp_path / "PATH.JBI")
    demo_report, _ = demo_job
    assert report["frames"] == demo_report["frames"] and report["reachable_fraction"] == 1.0
    assert report["max_deviation"] < 0.002
    # an AMC clip exported and read back: the same hand path
    clip, asf = shared_data / "cmu" / "13_17.amc", shared_data / "cmu" / "13.asf"
    exported = tmp_path / "13_17.csv"
    assert run("export", clip, "--asf", asf, "-o", exported).exit_code == 0
    transfer_ = Transfer(load_registry(), store=home)
    from_csv, from_amc = transfer_.load(exported, asf=asf), transfer_.load(clip, asf=asf)
    np.testing.assert_allclose(from_csv.path.positions, from_amc.path.positions, atol=1e-6)
    assert from_csv.notes["platform_parameters"] == from_amc.notes["platform_parameters"]
    assert_one_line_error(run("transfer", exported, "--fps", "60", "--to", "motoman", "-o",
                              tmp_path / "F.JBI"), 2, "--fps does not apply")


def test_a_dictionary_file_is_what_the_transfer_codes_with(home, tmp_path):
    """--dictionary FILE: the demonstration is coded on that dictionary (8 bases here, not
    the store's 25), and nothing is learned; one of another platform, or with a skill
    coded on another dictionary, is refused."""
    from stx.core.dictionary.model import MotionDictionary

    small = tmp_path / "small"
    learned = run("learn", "--platform", "human", "--trajectories", "200", "--bases", "8",
                  "--store", small)
    assert learned.exit_code == 0, learned.stderr
    (file,) = (small / "dictionaries").glob("*.npz")
    dictionary = MotionDictionary.load(file)
    before = sorted(home.glob("dictionaries/*.npz"))
    out = tmp_path / "SMALL.JBI"
    result = run("transfer", "--to", "motoman", "--dictionary", file, "-o", out, "--json",
                 env={"STX_HOME": str(home)})
    assert result.exit_code == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["dictionary"] == dictionary.id and dictionary.n_bases == 8
    assert report["codes"] <= 8 * report["windows"] and report["reachable_fraction"] == 1.0
    assert sorted(home.glob("dictionaries/*.npz")) == before
    other = MotionDictionary(dictionary.components, dictionary.reference, "motoman")
    other.save(tmp_path / "motoman.npz")
    assert_one_line_error(run("transfer", "--to", "motoman", "--dictionary",
                              tmp_path / "motoman.npz", "-o", tmp_path / "M.JBI",
                              env={"STX_HOME": str(home)}),
                          2, f"motoman.npz: dictionary {other.id} is for platform 'motoman', "
                             "not the source's 'human'")
    assert not (tmp_path / "M.JBI").exists()
