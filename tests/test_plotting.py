"""core/plotting.py: the one place --plot figures are drawn and written."""

import pytest

from stx.core.errors import InputError


def test_a_figure_is_written_whole_or_not_at_all(tmp_path):
    from stx.core.plotting import pyplot, save_figure

    plt = pyplot()
    with pytest.raises(InputError, match="cannot draw this format"):
        save_figure(plt.figure(), tmp_path / "figure.nosuchformat")
    assert list(tmp_path.iterdir()) == []
    assert save_figure(plt.figure(), tmp_path / "f.png").read_bytes().startswith(b"\x89PNG")


def test_equal_axes_draw_a_metre_as_long_on_every_axis():
    import numpy as np

    from stx.core.plotting import equal_axes, pyplot

    plt = pyplot()
    ax = plt.figure().add_subplot(projection="3d")
    # a flat path: 0.05 m in x, 0.25 m in y, 0.2 m in z (the demonstration on the HP3JC)
    points = np.array([[0.50, -0.25, 0.0], [0.55, 0.0, 0.2]])
    ax.plot(*points.T)
    equal_axes(ax, points)
    spans = [np.diff(get()) for get in (ax.get_xlim, ax.get_ylim, ax.get_zlim)]
    np.testing.assert_allclose(np.ravel(spans), 0.25)          # the widest span on each
    np.testing.assert_allclose([np.mean(get()) for get in (ax.get_xlim, ax.get_ylim,
                                                           ax.get_zlim)], [0.525, -0.125, 0.1])
    np.testing.assert_allclose(ax.get_box_aspect() / ax.get_box_aspect()[0], 1.0)
    assert (ax.get_xlabel(), ax.get_ylabel(), ax.get_zlabel()) == ("x (m)", "y (m)", "z (m)")
    plt.close("all")


def test_a_person_s_frame_is_drawn_upright_and_a_robot_s_as_it_is():
    import numpy as np

    from stx.core.plotting import frame_view

    p = np.array([[1.0, 2.0, 3.0]])
    human, robot = frame_view("human"), frame_view("motoman")
    assert human.points(p).tolist() == [[1.0, 3.0, 2.0]]      # y (up) on the vertical axis
    assert human.labels == ("x (m, left)", "z (m, forward)", "y (m, up)")
    assert robot.points(p).tolist() == [[1.0, 2.0, 3.0]]
    assert robot.labels == ("x (m)", "y (m)", "z (m)")


def test_cell_sides_widen_the_view_to_the_near_ones_and_name_all_in_the_legend():
    import numpy as np

    from stx.core.plotting import draw_cell_sides, equal_axes, pyplot

    plt = pyplot()
    ax = plt.figure().add_subplot(projection="3d")
    points = np.array([[0.4, -0.1, 0.1], [0.6, 0.1, 0.3]])      # a 0.2 m cube of view
    equal_axes(ax, points)
    draw_cell_sides(ax, {"lower": [None, None, 0.0], "upper": [5.0, None, None]})
    assert ax.get_zlim()[0] == pytest.approx(0.0)            # z >= 0 is 0.1 m below: drawn
    assert ax.get_xlim()[1] < 1.0                             # x <= 5 is far: not drawn
    np.testing.assert_allclose(np.ptp([ax.get_xlim(), ax.get_ylim(), ax.get_zlim()], axis=1),
                               0.3)                            # still a cube, now 0.3 m
    assert len(ax.collections) == 1                           # one plane
    (label,) = [line.get_label() for line in ax.get_lines()]
    assert label == "cell: z >= 0, x <= 5 (out of view) (m)"
    plt.close("all")


def test_the_verification_figure_shows_speeds_and_positions_against_the_limits():
    import numpy as np

    from stx.adapters.motoman import MotomanHP3JC
    from stx.core import JointTrajectory
    from stx.core.cell import Cell
    from stx.core.verification import verify_trajectory
    from stx.core.plotting import ENVELOPE_BINS
    from stx.core.verification_plot import draw_verification

    robot = MotomanHP3JC()
    lo, hi = robot.limits.lower, robot.limits.upper
    q = np.vstack([lo + 0.25 * (hi - lo), lo + 0.75 * (hi - lo)])
    q[:, 1:] = 0.5 * (lo[1:] + hi[1:])                        # only S moves, over 2 s
    trajectory = JointTrajectory([0.0, 20.0], q, robot.joint_names)
    fig = draw_verification(robot, verify_trajectory(robot, trajectory), program="X.JBI")
    tool, speeds, positions = fig.axes
    assert fig._suptitle.get_text().startswith("X.JBI on motoman: 2 positions")
    speed_s = speeds.get_lines()[0]
    assert speed_s.get_label() == "s"
    expected = 0.5 * (hi[0] - lo[0]) / 20.0 / robot.limits.velocity[0]
    np.testing.assert_allclose(speed_s.get_ydata(), [expected])
    np.testing.assert_allclose(positions.get_lines()[0].get_ydata(), [0.25, 0.75])
    np.testing.assert_allclose(positions.get_lines()[1].get_ydata(), [0.5, 0.5])
    # the tool leaves a cell whose floor is above its height: its points, named, in red
    height = robot.tool_positions(q)[:, 2].mean()
    cell = Cell.parse([f"z>={height + 0.01}"])
    fig = draw_verification(robot, verify_trajectory(robot, trajectory, cell=cell), cell=cell)
    labels = [c.get_label() for c in fig.axes[0].collections]
    assert any(label.startswith("outside the cell (") and "tool" in label for label in labels)
    # a long program is drawn as its envelope, not 35,000 segments per joint
    t = np.linspace(0.0, 1000.0, 5001)
    long = JointTrajectory(t, np.repeat(q[:1], len(t), axis=0), robot.joint_names)
    fig = draw_verification(robot, verify_trajectory(robot, long))
    assert len(fig.axes[2].get_lines()[0].get_ydata()) == ENVELOPE_BINS


def test_the_registration_figure_measures_the_registered_cloud_against_the_target():
    import numpy as np

    from stx.core.registration.plot import draw_registration
    from stx.core.sim3 import Sim3, rotation_about

    rng = np.random.default_rng(1)
    source = rng.uniform(-0.3, 0.3, (500, 3))
    transform = Sim3(1.5, rotation_about([0, 0, 1], 0.7), np.array([0.2, 0.0, 0.3]))
    fig = draw_registration(source, transform.apply(source) + [0.004, 0.0, 0.0], transform,
                            labels=("human", "baxter"))
    before, after, histogram = fig.axes
    assert before.get_zlabel() == "y (m, up)" and after.get_zlabel() == "z (m)"
    (median,) = [line for line in histogram.get_lines() if line.get_label().startswith("median")]
    # each registered point lies 4 mm from its own target point (or nearer to another)
    assert 0.0 < median.get_xdata()[0] <= 4.0 + 1e-9
