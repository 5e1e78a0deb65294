"""--fit-workspace with --goal keeps the goal: the registered path is scaled about it (the
path's end) by the largest factor the IK serves, and only where none does is it moved
with the rest (the goal-moved warning then says why). On the built-in demonstration to
the HP3JC: with the goal GOAL its path is out of reach unscaled (67 of 900 frames, the
hand's orientation), scaled about the goal by about 0.83 it is not."""

import json
import warnings

import numpy as np
import pytest

from clihelpers import LEARN, run
from stx.core.cell import Cell
from stx.core.fitting import STEPS
from stx.core.sim3 import Sim3
from stx.plugins.cell_ik import CLEARANCE, CellIK
from stx.plugins.transfer import Transfer

#: A goal (m, HP3JC base frame) the arm reaches, the demonstration moved there not.
GOAL = np.array([0.55, 0.0, 0.45])
#: Beyond the HP3JC's reach with the hand's orientation.
FAR_GOAL = np.array([0.75, 0.0, 0.3])
#: The bisection's resolution where the factor lies: SHRINKS' widest gap (0.1) / 2**STEPS.
TOLERANCE = 0.1 * 2.0 ** -STEPS


@pytest.fixture(scope="module")
def home(tmp_path_factory):
    """One store of registrations and dictionaries for the whole module."""
    return tmp_path_factory.mktemp("stx_home")


@pytest.fixture(scope="module")
def transfer(home):
    from stx.plugins.registry import load_registry

    return Transfer(load_registry(), store=home, dictionary_params={"n_trajectories": 1000})


@pytest.fixture(scope="module")
def robot(transfer):
    """``(platform, controller)`` of the HP3JC."""
    platform = transfer.registry.platform("motoman")
    return platform, transfer.registry.controller(platform)


def unfitted(transfer, goal):
    """``(source2target Sim3, decoded source positions (n, 3), registered CartesianPath)``:
    the demonstration decoded towards ``goal`` and registered as the transfer does before
    any fit."""
    recording = transfer.load()
    source = transfer.source_platform(recording)
    source2target, chain = transfer.chain(source, transfer.registry.platform("motoman"))
    path, _ = transfer.reproduce(recording, source, source2target.inverse().apply(goal))
    path = path.replace(orientations=path.orientations @ chain.chain.tool_offset)
    return source2target, path.positions, path.transformed(source2target, "motoman")


def scaled_about(path, goal, alpha):
    """``path`` with every point p at goal + alpha (p - goal), orientations kept."""
    return path.replace(positions=goal + alpha * (path.positions - goal))


def unreachable(solver, path) -> int:
    return solver.ik(path, orientation="source", allow_unreachable=True)[1]["unreachable_count"]


def quiet_run(transfer, tmp_path, name, **options):
    """The demonstration's transfer to the HP3JC towards GOAL with the fit, asserting that
    it warns of no goal moved."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = transfer.run(transfer.load(), "motoman", tmp_path / name, goal=GOAL,
                              fit_workspace=True, **options)
    assert not [w for w in caught if "--fit-workspace" in str(w.message)]
    return result


@pytest.fixture(scope="module")
def pinned(transfer, tmp_path_factory):
    return quiet_run(transfer, tmp_path_factory.mktemp("pinned"), "G.JBI")


def test_the_fit_scales_the_path_about_the_goal_by_the_largest_factor_the_arm_reaches(
        transfer, robot, pinned):
    platform, controller = robot
    source2target, source_points, registered = unfitted(transfer, GOAL)
    np.testing.assert_allclose(registered.positions[-1], GOAL, atol=1e-12)
    assert unreachable(controller, registered) > 0               # it needs a fit
    report, fit = pinned.report, pinned.report["fit_workspace"]
    alpha = fit["scale_factor"]
    assert 0.5 < alpha < 1.0
    # the goal stays put: the path's end and the written job's last point
    assert report["goal_miss"] < 1e-6
    assert np.linalg.norm(pinned.target_path.positions[-1] - GOAL) < 1e-6
    written = controller.read(pinned.outputs[0]).positions[-1]
    assert np.linalg.norm(platform.tool_positions(written) - GOAL) < 1e-4   # job's pulses
    # the path is the unfitted one scaled about the goal, by the transform reported
    expected = GOAL + alpha * (registered.positions - GOAL)
    np.testing.assert_allclose(pinned.target_path.positions, expected, atol=1e-9)
    applied = Sim3.from_dict(report["transform"])
    np.testing.assert_allclose(applied.apply(source_points), expected, atol=1e-9)
    assert applied.scale == pytest.approx(alpha * source2target.scale, rel=1e-12)
    np.testing.assert_allclose(applied.rotation, source2target.rotation, atol=1e-12)
    assert pinned.transform.allclose(applied)
    # the report: the factor, the shift that scaling about the goal implies
    centroid = registered.positions.mean(axis=0)
    np.testing.assert_allclose(fit["centroid"], centroid, atol=1e-12)
    np.testing.assert_allclose(fit["shift"], (1 - alpha) * (GOAL - centroid), atol=1e-12)
    np.testing.assert_allclose(fit["pivot"], GOAL)
    assert "about the goal (550.0, 0.0, 450.0) mm, which stays put" in fit["message"]
    assert fit["after"]["unreachable"] == 0 and fit["before"]["unreachable"] > 0
    # every frame reached at alpha, and no larger factor within the bisection's resolution
    assert unreachable(controller, pinned.target_path) == 0
    assert unreachable(controller, scaled_about(registered, GOAL, alpha + TOLERANCE)) > 0


def test_a_goal_beyond_reach_falls_back_to_moving_the_path_and_says_why(transfer, tmp_path):
    with pytest.warns(UserWarning) as caught:
        result = transfer.run(transfer.load(), "motoman", tmp_path / "F.JBI", goal=FAR_GOAL,
                              fit_workspace=True)
    (warning,) = [w for w in caught if "--fit-workspace" in str(w.message)]
    text = str(warning.message)
    assert "\n" not in text and text.startswith("--fit-workspace scaled and shifted the path")
    assert "it now ends" in text and "the goal itself is out of motoman's reach with the " \
                                     "source tool orientation" in text
    miss = np.linalg.norm(result.target_path.positions[-1] - FAR_GOAL)
    assert result.report["goal_miss"] == pytest.approx(miss) and miss > 0.05
    assert "pivot" not in result.report["fit_workspace"]
    assert "about the goal" not in result.report["fit_workspace"]["message"]


def test_the_reason_names_a_goal_outside_the_cell_or_beyond_reach(transfer, robot):
    from stx.plugins.fit import goal_unkept

    _, controller = robot
    _, _, registered = unfitted(transfer, GOAL)
    above = CellIK(controller, Cell.parse(["z<=0.4"]))
    assert goal_unkept(controller, above, registered, "source", GOAL) == \
        "the goal itself is outside the cell (z <= 0.4 m, kept 2 mm inside)"
    _, _, far = unfitted(transfer, FAR_GOAL)
    assert goal_unkept(controller, controller, far, "source", FAR_GOAL) == \
        "the goal itself is out of motoman's reach with the source tool orientation"
    # within 2 mm of the cell's side counts as outside, as the IK's frames do
    edge = CellIK(controller, Cell.parse(["z<=0.451"]))
    assert goal_unkept(controller, edge, registered, "free", GOAL).startswith(
        "the goal itself is outside the cell (z <= 0.451 m")


def test_with_a_cell_the_goal_stays_put_and_every_frame_inside_it(transfer, robot, pinned,
                                                                  tmp_path):
    platform, controller = robot
    cell = Cell.parse(["z>=0.1"])
    result = quiet_run(transfer, tmp_path, "C.JBI", cell=cell)
    fit = result.report["fit_workspace"]
    alpha = fit["scale_factor"]
    assert alpha < pinned.report["fit_workspace"]["scale_factor"]     # the cell binds
    assert result.report["goal_miss"] < 1e-6
    assert "inside the cell (z >= 0.1 m): scaled by" in fit["message"]
    _, _, registered = unfitted(transfer, GOAL)
    np.testing.assert_allclose(result.target_path.positions,
                               GOAL + alpha * (registered.positions - GOAL), atol=1e-9)
    # every frame's arm inside the cell (by its clearance), the job's moves too
    joints, _ = controller.ik(result.target_path, orientation="source")
    assert cell.check(platform, joints.positions, CLEARANCE).ok
    assert result.target_path.positions[:, 2].min() >= 0.1 + CLEARANCE
    assert result.report["cell"]["outside"] == 0
    inside = CellIK(controller, cell)
    assert unreachable(inside, scaled_about(registered, GOAL, alpha + TOLERANCE)) > 0


def test_the_cli_reports_the_goal_kept_and_the_fit(home, pinned, tmp_path):
    result = run("transfer", "--to", "motoman", "--goal", ",".join(map(str, GOAL)),
                 "--fit-workspace", "-o", tmp_path / "G.JBI", "--json", *LEARN,
                 env={"STX_HOME": str(home)})
    assert result.exit_code == 0, result.stderr
    assert "--fit-workspace scaled and shifted" not in result.stderr
    report = json.loads(result.stdout)
    assert report["goal_miss"] < 1e-6 and report["goal"] == GOAL.tolist()
    fit = report["fit_workspace"]
    assert fit["scale_factor"] == pytest.approx(pinned.report["fit_workspace"]["scale_factor"])
    assert "about the goal" in fit["message"] and report["transform"] == fit["transform"]
