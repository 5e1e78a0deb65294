"""``stx retime`` (issue 8, requirement 4 and 5): files in and out, limits, errors."""

import csv
import json

import numpy as np
import pytest

from clihelpers import assert_one_line_error, run, run_json
from retimecheck import distinct, distance_to_polyline, reference_polyline
from stx.adapters.baxter import BaxterRightArm

NAMES = ["s0", "s1", "e0", "e1", "w0", "w1", "w2"]


def baxter_waypoints(n=30):
    u = np.linspace(0, 1, n)
    return np.stack([0.5 * np.sin(2 * np.pi * u), -0.5 + 0.3 * np.cos(2 * np.pi * u), 0.4 * u,
                     1.0 + 0.2 * np.sin(4 * np.pi * u), 0.3 * u, 0.5 + 0.3 * u, -0.2 * u], axis=1)


def write_csv(path, rows, header=NAMES):
    with open(path, "w", newline="") as f:
        f.write(",".join(header) + "\n")
        for row in rows:
            f.write(",".join(str(x) for x in row) + "\n")
    return path


def read_output(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], np.array(rows[1:], dtype=float)


def test_retime_writes_a_trajectory_within_the_robot_limits(tmp_path):
    q = baxter_waypoints()
    src = write_csv(tmp_path / "path.csv", q)
    out = tmp_path / "out.csv"
    data = run_json("retime", src, "--robot", "baxter", "-o", out)
    header, table = read_output(out)
    assert header == ["t"] + NAMES
    t, pos = table[:, 0], table[:, 1:]
    rate = BaxterRightArm.controller_rate
    np.testing.assert_allclose(np.diff(t), 1 / rate, atol=1e-6)
    assert data["rate"] == rate and data["samples"] == len(t)
    assert t[-1] >= data["duration"] > t[-1] - 1 / rate
    np.testing.assert_allclose(pos[[0, -1]], q[[0, -1]], atol=1e-9)
    limits = BaxterRightArm().limits
    assert np.all(pos >= limits.lower) and np.all(pos <= limits.upper)
    # speeds between samples stay within the limits; positions on the spline
    assert np.all(np.abs(np.diff(pos, axis=0)) * rate <= limits.velocity * (1 + 1e-6))
    dev = distance_to_polyline(pos, reference_polyline(distinct(q), [0, len(distinct(q)) - 1]))
    assert dev.max() <= 1e-3
    assert set(data) >= {"duration", "max_deviation", "limits", "largest_fraction"}
    assert data["limits"]["w0"]["velocity"] == 4.0 and data["limits"]["s0"]["jerk"] == 40.0
    assert set(data["largest_fraction"]) == {"velocity", "acceleration", "jerk"}
    assert all(0 < f <= 1 + 1e-6 for f in data["largest_fraction"].values())
    assert data["max_deviation"] <= 1e-3


def test_rate_limits_and_speed_scale(tmp_path):
    src = write_csv(tmp_path / "path.csv", baxter_waypoints())
    base = run_json("retime", src, "--robot", "baxter", "-o", tmp_path / "a.csv")
    fine = run_json("retime", src, "--robot", "baxter", "-o", tmp_path / "b.csv", "--rate", 500)
    assert fine["samples"] == pytest.approx(5 * base["samples"], abs=10)
    half = run_json("retime", src, "--robot", "baxter", "-o", tmp_path / "c.csv",
                    "--speed-scale", 0.5)
    assert half["duration"] == pytest.approx(2 * base["duration"], rel=0.02)
    assert half["limits"]["s0"]["velocity"] == 0.75 and half["limits"]["s0"]["jerk"] == 5.0
    override = tmp_path / "limits.json"
    override.write_text(json.dumps({"s0": {"velocity": 0.3}, "w1": {"jerk": 20.0}}))
    slow = run_json("retime", src, "--robot", "baxter", "-o", tmp_path / "d.csv",
                    "--limits", override)
    assert slow["limits"]["s0"]["velocity"] == 0.3 and slow["limits"]["w1"]["jerk"] == 20.0
    assert slow["limits"]["s0"]["acceleration"] == 4.0
    assert slow["duration"] > 1.5 * base["duration"]
    assert slow["limit_fractions"]["s0"]["velocity"] > 0.95
    _, table = read_output(tmp_path / "d.csv")
    speed = np.abs(np.diff(table[:, 1])) / np.diff(table[:, 0])
    assert speed.max() <= 0.3 * (1 + 1e-6)


def test_columns_in_any_order_and_text_summary(tmp_path):
    q = baxter_waypoints(12)
    order = [6, 0, 5, 1, 4, 2, 3]
    src = write_csv(tmp_path / "path.csv", q[:, order], header=[NAMES[i] for i in order])
    result = run("retime", src, "--robot", "baxter", "-o", tmp_path / "out.csv")
    assert result.exit_code == 0, result.stderr
    assert "samples at 100 Hz" in result.stdout and "jerk" in result.stdout
    _, table = read_output(tmp_path / "out.csv")
    np.testing.assert_allclose(table[-1, 1:], q[-1], atol=1e-9)


@pytest.mark.parametrize("edit, message", [
    (lambda rows: rows.__setitem__(3, ["nan"] + rows[3][1:]), "path.csv:5: joint 's0' is nan"),
    (lambda rows: rows.__setitem__(2, rows[2][:3] + ["9.0"] + rows[2][4:]),
     "path.csv:4: waypoint 2 is outside the limits of joint 'e1'"),
    (lambda rows: rows.__setitem__(1, rows[1][:-1]), "path.csv:3: 6 values, expected 7"),
    (lambda rows: rows.__setitem__(1, ["x"] + rows[1][1:]), "path.csv:3: not a number"),
    (lambda rows: rows.__delitem__(slice(1, None)), "at least two waypoints, got 1"),
])
def test_bad_waypoints_are_one_line_errors(tmp_path, edit, message):
    rows = [[repr(float(x)) for x in row] for row in baxter_waypoints(6)]
    edit(rows)
    src = write_csv(tmp_path / "path.csv", rows)
    out = tmp_path / "out.csv"
    out.write_text("keep me\n")
    result = run("retime", src, "--robot", "baxter", "-o", out)
    assert_one_line_error(result, 2, message)
    assert out.read_text() == "keep me\n"


def test_bad_header_limits_and_options(tmp_path):
    q = baxter_waypoints(6)
    bad_header = write_csv(tmp_path / "h.csv", q, header=NAMES[:-1] + ["wrist"])
    assert_one_line_error(run("retime", bad_header, "--robot", "baxter", "-o", tmp_path / "o.csv"),
                          2, "h.csv:1: header must name the joints")
    src = write_csv(tmp_path / "path.csv", q)
    for spec, message in (({"s0": {"velocity": 0}}, "velocity must be a positive number"),
                          ({"s0": {"velocity": -1.0}}, "velocity must be a positive number"),
                          ({"elbow": {"jerk": 1.0}}, "no joint 'elbow'"),
                          ({"s0": {"torque": 1.0}}, "unknown limit 'torque'")):
        limits = tmp_path / "limits.json"
        limits.write_text(json.dumps(spec))
        assert_one_line_error(run("retime", src, "--robot", "baxter", "-o", tmp_path / "o.csv",
                                  "--limits", limits), 2, message)
    broken = tmp_path / "broken.json"
    broken.write_text('{"s0": {"velocity": 1.0,}}')
    assert_one_line_error(run("retime", src, "--robot", "baxter", "-o", tmp_path / "o.csv",
                              "--limits", broken), 2, "broken.json:1: not valid JSON")
    for option, value in (("--speed-scale", "0"), ("--speed-scale", "1.5"), ("--rate", "-5")):
        assert_one_line_error(run("retime", src, "--robot", "baxter", "-o", tmp_path / "o.csv",
                                  option, value), 2)
    assert not (tmp_path / "o.csv").exists()


def test_repeated_rows_are_fine(tmp_path):
    q = baxter_waypoints(8)
    q = np.insert(q, [3, 3, 5], q[[3, 3, 5]], axis=0)
    src = write_csv(tmp_path / "path.csv", q)
    data = run_json("retime", src, "--robot", "baxter", "-o", tmp_path / "out.csv")
    assert data["waypoints"] == len(q) and data["duration"] > 0


def test_a_joint_called_t_reads_back_with_the_time_first(tmp_path):
    """The HP3JC's joints are s, l, u, r, b, t: the output's header repeats t, and the
    trajectory reader takes the first t as the time and the other as the joint."""
    from stx.adapters.motoman import MotomanHP3JC
    from stx.core.errors import InputError
    from stx.core.retiming.files import read_trajectory_csv

    robot = MotomanHP3JC()
    names = list(robot.joint_names)
    assert names[-1] == "t"
    q = np.array([[0.0, 0.1, 0.2, 0.3, 0.4, 0.5], [0.2, 0.3, 0.1, 0.0, 0.5, -0.6]])
    out = tmp_path / "out.csv"
    run_json("retime", write_csv(tmp_path / "wp.csv", q, names), "--robot", "motoman", "-o", out)
    header, table = read_output(out)
    assert header == ["t"] + names
    trajectory, lines = read_trajectory_csv(out, names)
    np.testing.assert_array_equal(trajectory.t, table[:, 0])
    np.testing.assert_array_equal(trajectory.positions, table[:, 1:])
    np.testing.assert_allclose(trajectory.positions[[0, -1]], q, atol=1e-9)  # T is column 7
    assert lines[:2] == [2, 3]
    # the joints in any order after the time; the time anywhere else is refused
    write_csv(tmp_path / "moved.csv", table[:, [0, 6, 5, 4, 3, 2, 1]], ["t"] + names[::-1])
    np.testing.assert_array_equal(read_trajectory_csv(tmp_path / "moved.csv", names)[0].positions,
                                  table[:, 1:])
    write_csv(tmp_path / "late.csv", table[:, [1, 0, 2, 3, 4, 5, 6]],
              ["s", "t", "l", "u", "r", "b", "t"])
    with pytest.raises(InputError, match=r"late.csv:1: the first column must be 't'"):
        read_trajectory_csv(tmp_path / "late.csv", names)


def test_the_plot_shows_each_joint_against_each_limit_as_checked(tmp_path):
    """--plot: the figure's curves are the motion's own derivatives as fractions of the
    limits; their peaks are the fractions the 1 kHz check reports, and the positions
    span the waypoints' within the joints' ranges."""
    from stx.core.retiming import retime
    from stx.core.retiming.plot import draw_retimed

    q = baxter_waypoints()
    src = write_csv(tmp_path / "path.csv", q)
    data = run_json("retime", src, "--robot", "baxter", "-o", tmp_path / "out.csv", "--plot",
                    tmp_path / "r.png")
    assert data["plot"] == str(tmp_path / "r.png")
    assert (tmp_path / "r.png").read_bytes().startswith(b"\x89PNG")
    limits = BaxterRightArm().limits
    result = retime(q, limits)
    position, velocity, acceleration, jerk = draw_retimed(result).axes
    for ax, kind in ((velocity, "velocity"), (acceleration, "acceleration"), (jerk, "jerk")):
        for name in NAMES:
            # the joint's line, and its envelope's lower edge (same colour) if it has one
            (top,) = [line for line in ax.get_lines() if line.get_label() == name]
            curves = [line for line in ax.get_lines() if line.get_color() == top.get_color()]
            peak = max(np.nanmax(np.abs(c.get_ydata())) for c in curves)
            assert peak == pytest.approx(result.limit_fractions[name][kind], rel=1e-9), (kind, name)
    first = position.get_lines()[0]
    lo, hi = limits.lower[0], limits.upper[0]
    assert np.nanmin(first.get_ydata()) <= (q[:, 0].min() - lo) / (hi - lo) + 1e-3
    assert np.nanmax(first.get_ydata()) <= 1.0
