"""The excursion bound: a program whose tool swings far off the target path is not written."""

import json

import numpy as np
import pytest
from clihelpers import run

from stx.core.errors import LimitError
from stx.core.trajectory import JointTrajectory
from stx.plugins.excursion import (MAX_EXCURSION, PathDistance, check_excursion, largest_step,
                                   posture_change)

A12 = ("kinect", "msr_action3d", "a12_s01_e01_skeleton3D.txt")


def segment_distances(points, polyline):
    """Brute force: each point's distance to the nearest segment of the polyline."""
    a, b = polyline[:-1], polyline[1:]
    ab = b - a
    out = []
    for p in points:
        u = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.einsum("ij,ij->i", ab, ab), 0, 1)
        out.append(np.linalg.norm(a + u[:, None] * ab - p, axis=1).min())
    return np.array(out)


def test_path_distance_is_the_distance_to_the_polyline():
    rng = np.random.default_rng(3)
    polyline = np.cumsum(rng.normal(scale=0.05, size=(40, 3)), axis=0)
    points = polyline[rng.integers(0, 40, 200)] + rng.normal(scale=0.03, size=(200, 3))
    spacing = 2e-4
    got = PathDistance(polyline, spacing)(points)
    # the densified polyline's points lie on it: never nearer, at most half a spacing farther
    exact = segment_distances(points, polyline)
    assert np.all(got >= exact - 1e-12) and np.all(got <= exact + spacing / 2 + 1e-12)


def joints(q, t=None):
    q = np.asarray(q, dtype=float)
    return JointTrajectory(np.arange(len(q)) * 0.1 if t is None else t, q, ("a", "b"))


def test_within_the_bound_or_without_one_nothing_is_raised():
    away, when = np.array([0.0, 0.02, 0.1]), np.array([0.0, 1.0, 2.0])
    q = joints([[0, 0], [3, 0]])
    check_excursion(away, when, 0.1, q, "fixed")        # exactly at the bound: allowed
    check_excursion(away * 100, when, None, q, "fixed")


def test_a_swing_beyond_the_bound_names_where_how_far_and_the_posture_change():
    away = np.array([0.0, 0.01, 0.4504, 0.02])
    when = np.array([0.0, 1.0, 216.16, 217.0])
    q = joints([[0.0, 0.0], [0.01, 0.0], [0.02, 3.92], [0.03, 3.9]], t=[0.0, 0.5, 1.0, 1.5])
    with pytest.raises(LimitError) as caught:
        check_excursion(away, when, 0.1, q, "source")
    message = str(caught.value)
    assert "450 mm" in message and "t = 216.16 s" in message and "100 mm allowed" in message
    # the largest step: joint 'b', 3.92 rad = 225 deg, from frame 1 to frame 2 (t = 1 s)
    assert "step: 'b' turns 225 deg between frames 1 and 2, t = 1.000 s of the path" in message
    assert "--orientation free" in message and "nothing written" in message
    assert "\n" not in message


def test_a_swing_with_small_joint_steps_names_no_posture_change_nor_free():
    q = joints([[0.0, 0.0], [0.2, 0.1], [0.4, 0.2]])
    with pytest.raises(LimitError) as caught:
        check_excursion(np.array([0.0, 0.2]), np.array([0.0, 1.0]), 0.1, q, "free")
    message = str(caught.value)
    assert "200 mm" in message and "posture" not in message and "--orientation free" not in message


@pytest.fixture(scope="module")
def home(tmp_path_factory):
    return tmp_path_factory.mktemp("excursion-home")


def transfer_a12(shared_data, home, out, *extra):
    """Kinect a12 (49 frames) --direct --fit-workspace to the HP3JC, fixed orientation: the
    IK changes the arm's posture at frame 18 (front/up -> back/down), swinging the tool
    about 126 mm off the path."""
    return run("transfer", shared_data.joinpath(*A12), "--to", "motoman", "--direct",
               "--fit-workspace", "-o", out, *extra, env={"STX_HOME": str(home)})


def test_a_posture_change_that_swings_the_tool_is_refused_and_nothing_written(
        shared_data, home, tmp_path):
    out = tmp_path / "jobs" / "A12.JBI"
    done = transfer_a12(shared_data, home, out)
    assert done.exit_code == LimitError.exit_code, done.stderr
    error = done.stderr.strip().splitlines()[-1]
    assert error.startswith("Error: ") and "Traceback" not in done.stderr
    mm = float(error.split("by up to ")[1].split(" mm")[0])
    assert mm > 1000 * MAX_EXCURSION and "posture" in error and "--orientation free" in error
    assert not out.exists() and not any(tmp_path.rglob("*.JBI"))


def test_a_larger_bound_writes_it_and_the_report_shows_the_excursion(shared_data, home, tmp_path):
    out = tmp_path / "A12.JBI"
    done = transfer_a12(shared_data, home, out, "--max-excursion", "inf", "--json")
    assert done.exit_code == 0, done.stderr
    report = json.loads(done.stdout)
    assert report["excursion"]["max"] > MAX_EXCURSION and out.exists()
    bound = 1000 * report["excursion"]["max"] + 1      # just above what it swings: allowed
    again = transfer_a12(shared_data, home, tmp_path / "B.JBI", "--max-excursion", f"{bound:.0f}")
    assert again.exit_code == 0, again.stderr
    # the report and the summary say which joint turns where
    step = report["largest_step"]
    assert step["value"] == report["largest_joint_step"] >= 0.5
    assert f"  the arm changes posture: {step['joint']!r} turns " in again.stdout
    assert f"between frames {step['frame']} and {step['frame'] + 1}" in again.stdout


def test_the_largest_step_by_hand():
    q = np.zeros((4, 3))
    q[2, 1], q[3, 1], q[3, 2] = 0.2, 0.9, -0.3            # 'b': 0.2 then 0.7; 'c': 0.3
    joints = JointTrajectory(np.array([0.0, 0.5, 1.0, 1.5]), q, ("a", "b", "c"))
    assert largest_step(joints) == {"value": pytest.approx(0.7), "joint": "b", "frame": 2,
                                    "t": 1.5}
    assert posture_change(largest_step(joints)) == ("'b' turns 40 deg between frames 2 and 3, "
                                                    "t = 1.500 s of the path")
    small = JointTrajectory(joints.t, q * 0.5, joints.joint_names)
    assert posture_change(largest_step(small)) == "" and posture_change(None) == ""
    assert largest_step(JointTrajectory(joints.t[:1], q[:1], joints.joint_names)) is None


def test_the_program_as_written_is_checked_too_and_removed_beyond_the_bound(shared_data, home,
                                                                           tmp_path):
    """The controller's joint moves between the job's points swing a little farther than the
    retimed motion's samples (a12: 126.36 against 126.31 mm): a bound between the two passes
    the check before writing and fails on the program read back, which is then removed."""
    from stx.plugins.transfer import Transfer

    transfer = Transfer(store=home)
    recording = transfer.load(shared_data.joinpath(*A12))
    free = transfer.run(recording, "motoman", tmp_path / "FREE.JBI", direct=True,
                        fit_workspace=True, max_excursion=None)
    before = PathDistance(free.target_path.positions)(
        free.platform.tool_positions(free.trajectory.positions)).max()
    written = free.report["excursion"]["max"]
    assert written > before
    out = tmp_path / "MID.JBI"
    with pytest.raises(LimitError, match="nothing written"):
        transfer.run(recording, "motoman", out, direct=True, fit_workspace=True,
                     max_excursion=(before + written) / 2)
    assert not out.exists()


@pytest.mark.parametrize("bound", [0, -0.1, float("inf"), float("nan"), "0.1", True])
def test_a_bound_that_is_not_a_positive_number_of_metres_is_refused(bound, tmp_path):
    from stx.core.errors import InputError
    from stx.plugins.transfer import Transfer

    transfer = Transfer(store=tmp_path)
    with pytest.raises(InputError, match="max_excursion must be a positive number"):
        transfer.run(transfer.load(), "motoman", tmp_path / "X.JBI", max_excursion=bound)
    assert not any(tmp_path.rglob("*.JBI"))


@pytest.mark.parametrize("value", ["0", "-5", "abc", "nan"])
def test_the_cli_refuses_a_bound_out_of_range(value, tmp_path):
    result = run("transfer", "--to", "motoman", "-o", tmp_path / "X.JBI", "--max-excursion",
                 value, env={"STX_HOME": str(tmp_path)})
    assert result.exit_code == 2 and "--max-excursion" in result.stderr


def test_a_batch_s_workers_keep_the_bound(shared_data, home, tmp_path):
    """The first clip is written in the main process, a12 in a worker: it is refused there
    with the same error, and the bound given is the one the worker applies."""
    a01 = shared_data / "kinect" / "msr_action3d" / "a01_s01_e01_skeleton3D.txt"
    clips = [a01, shared_data.joinpath(*A12)]
    common = ("transfer", *clips, "--to", "motoman", "--direct", "--fit-workspace",
              "--jobs", "2", "--json")
    refused = run(*common, "-o", tmp_path / "a", env={"STX_HOME": str(home)})
    report = json.loads(refused.stdout)
    assert refused.exit_code == LimitError.exit_code
    assert [len(report["transfers"]), len(report["failed"])] == [1, 1]
    assert "posture" in report["failed"][0]["error"]
    assert not any((tmp_path / "a" / "a12_s01_e01_skeleton3D").glob("*.JBI"))
    allowed = run(*common, "--max-excursion", "1000", "-o", tmp_path / "b",
                  env={"STX_HOME": str(home)})
    assert allowed.exit_code == 0 and len(json.loads(allowed.stdout)["transfers"]) == 2


def test_a_small_swing_over_a_small_bound_is_said_in_figures_that_show_it():
    q = joints([[0.0, 0.0], [0.01, 0.0]])
    with pytest.raises(LimitError) as caught:
        check_excursion(np.array([0.0, 4.2e-4]), np.array([0.0, 1.0]), 1e-4, q, "free")
    assert "by up to 0.42 mm" in str(caught.value) and "the 0.1 mm allowed" in str(caught.value)
