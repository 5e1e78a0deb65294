"""What a transfer reports about the program it wrote: its deviation from the target path
measured both ways, a goal the fit moved the path off, the figure of it; and a clip read
with the built-in arm."""

import numpy as np
import pytest

from stx.plugins.transfer import Transfer


@pytest.fixture(scope="module")
def home(tmp_path_factory):
    """One store of registrations and dictionaries for the whole module."""
    return tmp_path_factory.mktemp("stx_home")


def test_the_transfer_figure_shows_the_person_upright_and_the_deviation_as_written(
        home, tmp_path):
    """The figure's three panels: the demonstration in the human frame (y up on the
    vertical axis), the target path against the tool path in the robot's base frame,
    and the deviation of the program as written from each target point."""
    from stx.plugins.registry import load_registry
    from stx.plugins.transfer_plot import draw_transfer

    t = Transfer(load_registry(), store=home, dictionary_params={"n_trajectories": 1000})
    recording = t.load()
    result = t.run(recording, "motoman", tmp_path / "D.JBI")
    fig = draw_transfer(recording, result)
    source, target, deviation = fig.axes
    assert source.get_zlabel() == "y (m, up)" and target.get_zlabel() == "z (m)"
    xs, ys, zs = source.get_lines()[0].get_data_3d()
    np.testing.assert_array_equal(zs, recording.path.positions[:, 1])
    np.testing.assert_array_equal(ys, recording.path.positions[:, 2])
    curve = deviation.get_lines()[0]
    np.testing.assert_array_equal(curve.get_xdata(), result.target_path.t)
    assert curve.get_ydata().max() == pytest.approx(1000 * result.deviation.max())
    assert result.report["max_deviation"] >= result.deviation.max()
    assert "time scale" in fig._suptitle.get_text()


def test_a_clip_with_no_asf_beside_it_is_read_and_registered_as_the_generic_arm(tmp_path,
                                                                               shared_data):
    """07_05.amc alone in a folder: read with the built-in adult, whose recording names no
    ASF file, so the transfer's source platform is the generic arm (before: "built-in
    generic adult: no such ASF file")."""
    import shutil

    from stx.adapters.human.platform import HumanArm
    from stx.plugins.registry import load_registry

    clip = tmp_path / "clip.amc"
    shutil.copy(shared_data / "cmu" / "07_05.amc", clip)
    t = Transfer(load_registry(), store=tmp_path / "store")
    recording = t.load(clip)
    assert recording.notes["asf_source"].startswith("none found")
    assert recording.notes["platform_parameters"] == {"asf": None}
    assert t.source_platform(recording).definition_hash() == HumanArm().definition_hash()


def test_the_deviation_is_measured_both_ways_so_a_tool_leaving_the_path_shows():
    """A program whose S axis turns 1.2 rad between two points while the target is the
    straight line between their tool points: every target point lies near the tool's
    arc only at the ends, and the arc bulges away from the line. Both directions are
    checked against brute force on the joint move sampled independently."""
    from stx.adapters.motoman import MotomanHP3JC
    from stx.core import CartesianPath
    from stx.plugins.transfer import written_deviation

    robot = MotomanHP3JC()
    q = np.zeros((2, 6))
    q[0, 0], q[1, 0] = -0.6, 0.6
    q[:, 1], q[:, 2] = 0.3, -0.2
    ends = robot.tool_positions(q)
    line = ends[0] + np.linspace(0, 1, 201)[:, None] * (ends[1] - ends[0])
    along, away, when = written_deviation(robot, q, CartesianPath(np.linspace(0, 2, 201), line),
                                          times=[0.0, 2.0])
    arc = robot.tool_positions(q[0] + np.linspace(0, 1, 4001)[:, None] * (q[1] - q[0]))
    line_dense = ends[0] + np.linspace(0, 1, 40001)[:, None] * (ends[1] - ends[0])

    def nearest(points, to):
        return np.array([np.linalg.norm(to - p, axis=1).min() for p in points])

    radius = np.hypot(*ends[0][:2])
    sagitta = radius * (1 - np.cos(0.6))            # the arc's bulge from its chord
    assert away.max() == pytest.approx(sagitta, abs=3e-4)
    assert away.max() == pytest.approx(nearest(arc[::20], line_dense).max(), abs=3e-4)
    assert along.max() == pytest.approx(nearest(line[::5], arc).max(), abs=3e-4)
    assert set(when) <= {0.0, 2.0} and when[np.argmax(away)] == 0.0
    # a wrist flip (R and T half a turn, B mirrored) at a standstill: the tool point and
    # orientation are the same at both ends, so the target is one point; it lies on the
    # tool path (along 0), but the tool swings around the wrist centre in between
    flip = np.array([[0.0, 0.3, -0.2, 0.2, 0.8, 0.1],
                     [0.0, 0.3, -0.2, 0.2 + np.pi, -0.8, 0.1 + np.pi]])
    frames = robot.fk_all(flip)[:, -1]
    np.testing.assert_allclose(frames[0], frames[1], atol=1e-12)
    still = CartesianPath(np.linspace(0, 1, 10), np.repeat(frames[:1, :3, 3], 10, axis=0))
    along, away, _ = written_deviation(robot, flip, still)
    swing = robot.tool_positions(flip[0] + np.linspace(0, 1, 4001)[:, None] * (flip[1] - flip[0]))
    assert along.max() < 1e-9
    assert away.max() == pytest.approx(np.linalg.norm(swing - frames[0, :3, 3], axis=1).max(),
                                       abs=1e-6)
    assert away.max() > 0.1                           # the tool is 0.135 m from the wrist


def test_a_fit_that_moves_the_skill_off_its_goal_says_how_far(home, tmp_path):
    """A goal beyond the HP3JC's reach with --fit-workspace: the fit shifts the whole path,
    its end with it; the report's goal_miss is that distance and a warning says so."""
    from stx.plugins.registry import load_registry

    t = Transfer(load_registry(), store=home, dictionary_params={"n_trajectories": 1000})
    goal = np.array([0.75, 0.0, 0.3])
    with pytest.warns(UserWarning, match=r"--fit-workspace scaled and shifted the path after "
                                         r"its end was moved to the goal, so it now ends \d+ mm"):
        result = t.run(t.load(), "motoman", tmp_path / "G.JBI", goal=goal, fit_workspace=True)
    miss = np.linalg.norm(result.target_path.positions[-1] - goal)
    assert result.report["goal_miss"] == pytest.approx(miss) and miss > 0.05
    assert result.report["goal"] == goal.tolist()
    from stx.plugins.transfer_plot import draw_transfer

    target = draw_transfer(t.load(), result).axes[1]      # the goal is marked where it is
    (star,) = [c for c in target.collections if c.get_label() == "goal"]
    np.testing.assert_allclose(np.ravel(star._offsets3d), goal)


def test_a_kinect_clip_resampled_reports_its_file_s_frames_too(home, tmp_path, shared_data):
    """MSRC-12 P1_1_3A: 940 frames in the file, whose stamps leave gaps; resampled at an even
    30 Hz it is 994 path frames, which the IK and the reach counts are about."""
    from clihelpers import run

    clip = shared_data / "kinect" / "msrc12" / "P1_1_3A_p06.csv"
    args = ("transfer", clip, "--to", "motoman", "--direct", "--fit-workspace",
            "--orientation", "free", "-o", tmp_path / "P.JBI")
    result = run(*args, env={"STX_HOME": str(home)})
    assert result.exit_code == 0, result.stderr
    assert "frames 994 (940 in the file, resampled)," in result.stdout
    t = Transfer(store=home)
    report = t.run(t.load(clip), "motoman", tmp_path / "Q.JBI", direct=True,
                   fit_workspace=True, orientation="free").report
    assert (report["frames"], report["source_frames"]) == (994, 940)
    demo = t.run(t.load(), "motoman", tmp_path / "D.JBI", direct=True).report
    assert demo["frames"] == demo["source_frames"] == 900
