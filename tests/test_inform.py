"""INFORM writer (issue 6, requirement 5): golden files, VJ by hand, limits, names, splitting.

Golden files live in tests/data/inform/ and are compared as exact bytes. To
regenerate them after a deliberate format change: STX_UPDATE_GOLDEN=1 pytest
tests/test_inform.py, then review the diff by eye.
"""

import os
from datetime import datetime
from pathlib import Path

import numpy as np
import pytest

from stx.adapters.motoman import MotomanHP3JC
from stx.adapters.motoman.inform import (check_job_name, part_names, plan_moves,
                                         select_job_points, write_jobs)
from stx.adapters.motoman.inform_reader import read_program
from stx.core import InputError, JointTrajectory, LimitError

GOLDEN = Path(__file__).parent / "data" / "inform"
DATE = datetime(2024, 1, 15, 10, 30)
ROBOT = MotomanHP3JC()
NAMES = ROBOT.joint_names


def traj(t, deg):
    return JointTrajectory(np.asarray(t, float), np.radians(np.asarray(deg, float)), NAMES)


def reference_example():
    # shared/reference/inform-jbi.md section 6: the same three joint targets
    return traj([0, 0.5, 1.5], [[0, 0, 0, 0, 0, 0], [10, -10, 10, 0, -10, 0],
                                [20, -5, 5, 10, -20, 10]])


def pause():
    return traj([0, 1, 3, 4], [[0] * 6, [20, 10, 0, 0, 0, 0], [20, 10, 0, 0, 0, 0],
                               [0, 10, 10, 0, -10, 30]])


def seven_points():
    deg = [[5 * k, 4 * (k % 2), -3 * k, k * k, -k, 4 * k] for k in range(7)]   # no 3 in line
    return traj(np.arange(7) * 0.25, deg)


def dense_corner():
    # 201 samples of two constant-speed joint lines: thinned to the corner and ends
    t = np.linspace(0, 2, 201)
    s = np.minimum(t, 1.0)
    u = np.maximum(t - 1.0, 0.0)
    deg = np.column_stack([30 * s, -10 * s, 20 * u, np.zeros(201), -15 * u, 45 * s - 45 * u])
    return traj(t, deg)


CASES = {
    "XFER01": (reference_example, {}),
    "PAUSE": (pause, {}),
    "SPLIT": (seven_points, {"max_points": 3}),
    "DENSE": (dense_corner, {"comment": "STX GOLDEN"}),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_golden_jobs(name, tmp_path):
    build, options = CASES[name]
    written = write_jobs(ROBOT, build(), tmp_path / f"{name}.JBI", date=DATE, **options)
    assert written[0].name == f"{name}.JBI"
    for path in written:
        data = path.read_bytes()
        assert data.endswith(b"\r\nEND\r\n") and b"\n" not in data.replace(b"\r\n", b"")
        data.decode("ascii")
        golden = GOLDEN / path.name
        if os.environ.get("STX_UPDATE_GOLDEN"):
            golden.parent.mkdir(parents=True, exist_ok=True)
            golden.write_bytes(data)
        assert data == golden.read_bytes(), f"{path.name} differs from its golden file"
    expected = {f.name for f in GOLDEN.glob(f"{name}*.JBI")}
    assert {p.name for p in written} == expected


def test_golden_split_calls_its_parts_in_order():
    main = (GOLDEN / "SPLIT.JBI").read_bytes().decode()
    assert "CALL JOB:SPLIT_1\r\nCALL JOB:SPLIT_2\r\nCALL JOB:SPLIT_3\r\nEND" in main
    # each part after the first starts on the point the previous one ended on, with PL=0
    ends = []
    for k in (1, 2, 3):
        lines = (GOLDEN / f"SPLIT_{k}.JBI").read_text().splitlines()
        points = [ln.split("=")[1] for ln in lines if ln.startswith("C0")]
        assert len(points) <= 3
        if ends:
            assert points[0] == ends[-1]
        ends.append(points[-1])
        first_move = next(ln for ln in lines if ln.startswith("MOVJ"))
        assert first_move.endswith("PL=0")


def test_vj_by_hand():
    # L moves 10 degrees = round(25467.3) = 25467 pulses = 9.999882 deg in 0.5 s;
    # L's limit is 180 deg/s: 100 * 9.999882 / (0.5 * 180) = 11.1110 -> rounded up 11.12.
    t = np.array([0.0, 0.5])
    pulses = ROBOT.angles_to_pulses(np.radians([[0] * 6, [0, 10, 0, 0, 0, 0]]))
    assert pulses[1, 1] == 25467
    vj, timers, implied = plan_moves(ROBOT, t, pulses)
    assert vj[1] == 11.12 and timers[1] == 0
    assert implied[1] == pytest.approx(25467 / 2546.73 / 180 / 0.1112)
    # the reference example's first segment in the golden file
    assert "MOVJ C00001 VJ=11.12 PL=3" in (GOLDEN / "XFER01.JBI").read_text()


def test_pause_becomes_a_timer():
    text = (GOLDEN / "PAUSE.JBI").read_bytes().decode()
    # the move onto the same point needs nothing: VJ 0.01 (the minimum) and a 2 s TIMER
    assert "MOVJ C00002 VJ=0.01 PL=3\r\nTIMER T=2.00" in text


def test_a_segment_over_the_speed_limit_is_never_written(tmp_path):
    # S at 210 deg/s: 30 degrees in 0.1 s needs 143 %
    fast = traj([0, 0.1], [[0] * 6, [30, 0, 0, 0, 0, 0]])
    with pytest.raises(LimitError, match=r"needs 142\.8\d % of joint 's'"):
        write_jobs(ROBOT, fast, tmp_path / "FAST.JBI")
    assert not list(tmp_path.iterdir())


def test_positions_outside_the_limits_are_never_written(tmp_path):
    far = traj([0, 10], [[0] * 6, [0, 149, 0, 0, 0, 0]])        # L limit 145 with the margin
    with pytest.raises(LimitError, match="joint 'l'"):
        write_jobs(ROBOT, far, tmp_path / "FAR.JBI")
    assert not list(tmp_path.iterdir())


def test_job_names(tmp_path):
    for bad in ("toolong99", "1ABC", "A-B", "", "ab"):
        with pytest.raises(InputError, match="not valid on an NX100"):
            check_job_name(bad)
    assert check_job_name("A_1") == "A_1"
    # the file name follows the job name, upper case
    written = write_jobs(ROBOT, reference_example(), tmp_path / "demo.jbi", date=DATE)
    assert written == [tmp_path / "DEMO.JBI"] and b"//NAME DEMO\r\n" in written[0].read_bytes()
    with pytest.raises(InputError, match="give a job name"):
        write_jobs(ROBOT, reference_example(), tmp_path)
    assert write_jobs(ROBOT, reference_example(), tmp_path, name="IN_DIR")[0].name == "IN_DIR.JBI"


def test_part_names_reserve_room_and_never_collide():
    assert part_names("XFER", 3) == ["XFER_1", "XFER_2", "XFER_3"]
    long = part_names("ABCDEFGH", 12)
    assert long[0] == "ABCDE_01" and len(set(long)) == 12 and all(len(n) <= 8 for n in long)
    tricky = part_names("JOBX_003", 120)            # JOBX_001..JOBX_120 would contain JOBX_003
    assert "JOBX_003" not in tricky and len(set(tricky)) == 120
    assert all(len(n) <= 8 for n in tricky)


def test_thinning_keeps_every_sample_within_the_tolerance():
    rng = np.random.default_rng(4)
    t = np.linspace(0, 10, 1001)
    q = 0.5 * np.sin(np.outer(t, rng.uniform(0.2, 1.0, 6)) + rng.uniform(0, 6, 6))
    tol = np.radians(0.05)
    keep = select_job_points(t, q, tol)
    assert keep[0] == 0 and keep[-1] == 1000 and len(keep) < 200
    interp = np.column_stack([np.interp(t, t[keep], q[keep, j]) for j in range(6)])
    assert np.abs(interp - q).max() <= tol
    # a looser tolerance keeps fewer points
    assert len(select_job_points(t, q, 4 * tol)) < len(keep)


def test_split_job_reads_back_like_the_single_job(tmp_path):
    t = np.linspace(0, 25, 2501)
    q = np.column_stack([0.8 * np.sin(0.7 * t), 0.4 * np.sin(0.5 * t), 0.5 * np.cos(0.3 * t),
                         np.sin(0.9 * t), 0.6 * np.sin(1.1 * t), 2 * np.sin(0.2 * t)])
    trajectory = JointTrajectory(t, q, NAMES)
    single = write_jobs(ROBOT, trajectory, tmp_path / "one" / "LONG.JBI", tolerance=0.0,
                        max_points=99999)
    split = write_jobs(ROBOT, trajectory, tmp_path / "two" / "LONG.JBI", tolerance=0.0)
    assert len(single) == 1 and [p.name for p in split] == ["LONG.JBI", "LONG_1.JBI",
                                                           "LONG_2.JBI", "LONG_3.JBI"]
    a = read_program(single[0], ROBOT)
    b = read_program(split[0], ROBOT)
    assert b.jobs == ["LONG", "LONG_1", "LONG_2", "LONG_3"]
    np.testing.assert_array_equal(a.trajectory.positions, b.trajectory.positions)
    np.testing.assert_allclose(a.trajectory.t, b.trajectory.t, atol=1e-9)


def test_implied_timing_matches_the_trajectory(tmp_path):
    t = np.linspace(0, 8, 801)
    q = np.column_stack([0.8 * np.sin(0.7 * t), 0.4 * np.sin(0.5 * t), 0.5 * np.cos(0.3 * t),
                         np.sin(0.9 * t), 0.6 * np.sin(1.1 * t), 2 * np.sin(0.2 * t)])
    written = write_jobs(ROBOT, JointTrajectory(t, q, NAMES), tmp_path / "TIME.JBI")
    back = read_program(written[0], ROBOT).trajectory
    keep = select_job_points(t, q)
    assert len(back) == len(keep)
    # positions: the written pulses; times: never late, and within one segment's
    # VJ rounding (0.01 of VJ) of the trajectory's time stamps
    np.testing.assert_allclose(back.positions, q[keep], atol=np.radians(1 / 900))
    lag = t[keep] - back.t
    assert lag.min() >= -1e-9
    assert lag.max() <= 0.01 * np.diff(t[keep]).max()


def test_a_split_job_is_written_all_or_nothing(tmp_path):
    (tmp_path / "SPLIT_2.JBI").mkdir()          # a part that cannot be written
    with pytest.raises(IsADirectoryError) as err:
        write_jobs(ROBOT, seven_points(), tmp_path / "SPLIT.JBI", date=DATE, max_points=3)
    assert err.value.filename == str(tmp_path / "SPLIT_2.JBI")     # the job, not a temporary
    assert [p.name for p in tmp_path.iterdir()] == ["SPLIT_2.JBI"]  # no main job, no parts


def test_a_failed_rewrite_leaves_the_old_split_job_as_it_was(tmp_path, monkeypatch):
    written = write_jobs(ROBOT, seven_points(), tmp_path / "SPLIT.JBI", date=DATE, max_points=3)
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    replace = os.replace

    def full_disk_at_the_main_job(src, dst):
        if Path(dst) == written[0]:
            raise OSError(28, "No space left on device", src)
        replace(src, dst)

    monkeypatch.setattr(os, "replace", full_disk_at_the_main_job)
    with pytest.raises(OSError, match="No space") as err:
        write_jobs(ROBOT, pause(), tmp_path / "SPLIT.JBI", date=datetime(2025, 2, 2),
                   max_points=2)
    assert err.value.filename == str(written[0])
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before


def test_a_long_pause_becomes_timers_the_reader_accepts(tmp_path):
    long_pause = traj([0, 1, 1501, 1502], [[0] * 6, [20, 10, 0, 0, 0, 0], [20, 10, 0, 0, 0, 0],
                                            [0, 10, 10, 0, -10, 30]])
    written = write_jobs(ROBOT, long_pause, tmp_path / "WAIT.JBI", date=DATE)
    timers = [float(line[len("TIMER T="):]) for line in written[0].read_text().splitlines()
              if line.startswith("TIMER")]
    assert len(timers) == 3 and max(timers) <= 655.35
    back = read_program(written[0], ROBOT).trajectory
    assert 1501.99 <= back.duration <= 1502
