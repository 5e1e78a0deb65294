"""Reachability reports and --fit-workspace for the HP3JC (issue 6, requirement 3)."""

import numpy as np
import pytest

from stx.adapters.motoman import MotomanHP3JC
from stx.adapters.motoman.closed_form import HP3JCGeometry
from stx.adapters.motoman.ik import solve_path
from stx.adapters.motoman.orientation import tool_down_rotation
from stx.adapters.motoman.reach import ReachReport, fit_workspace, reach_report
from stx.adapters.motoman.workspace import signed_distance
from stx.core import CartesianPath, Sim3, UnreachableError
from stx.core.sim3 import rotation_about

ROBOT = MotomanHP3JC()
GEOM = HP3JCGeometry(ROBOT)
CELL_TOL = 0.004     # the distance fields are rasters of 2-3 mm cells


def test_distance_of_points_straight_out_by_hand():
    # Along +x at the L axis height the wrist region ends at a2 + c from the L axis,
    # and with a free orientation the tool reaches l6 further.
    out = np.array([0.1, 0.25])
    wrist = np.column_stack([GEOM.a2 + GEOM.c + out, [0, 0], [GEOM.d1, GEOM.d1]])
    np.testing.assert_allclose(signed_distance(GEOM, wrist, free=False), out, atol=CELL_TOL)
    tool = np.column_stack([GEOM.a2 + GEOM.c + GEOM.l6 + out, [0, 0], [GEOM.d1, GEOM.d1]])
    np.testing.assert_allclose(signed_distance(GEOM, tool, free=True), out, atol=CELL_TOL)
    # rotating about the S axis changes nothing inside S's range
    turned = tool @ rotation_about([0, 0, 1], 1.0).T
    np.testing.assert_allclose(signed_distance(GEOM, turned, free=True), out, atol=CELL_TOL)


def test_reachable_configurations_lie_inside_the_wrist_field():
    q = np.random.default_rng(0).uniform(ROBOT.limits.lower, ROBOT.limits.upper, (5000, 6))
    pose = ROBOT.fk(q)
    wrist = GEOM.wrist_centres(pose[:, :3, 3], pose[:, :3, :3])
    assert signed_distance(GEOM, wrist, free=False).max() < CELL_TOL


def test_report_counts_the_ik_verdict_and_the_worst_distance():
    t = np.linspace(0, 1, 101)
    x = np.linspace(0.3, 0.9, 101)
    path = CartesianPath(t, np.column_stack([x, np.zeros(101), np.full(101, GEOM.d1 - GEOM.l6)]))
    result = solve_path(ROBOT, path, "fixed")        # tool down: wrist centre at L height
    report = reach_report(ROBOT, result)
    assert report.unreachable == (~result.valid).sum() > 0
    assert report.worst_frame == 100
    assert report.worst_distance == pytest.approx(0.9 - (GEOM.a2 + GEOM.c), abs=CELL_TOL)
    assert report.reachable_fraction == pytest.approx(result.valid.mean())
    assert "out of the arm's reach" in report.message()
    assert "--fit-workspace" in report.message()                  # the way out, unless it failed
    assert "--fit-workspace" not in report.message(suggest_fit=False)
    assert set(report.to_dict()) >= {"frames", "unreachable", "reachable_fraction", "worst_distance"}


def test_the_report_counts_the_points_a_free_orientation_would_reach():
    """A line at the flange's height with the tool held down: the far points are out of
    reach, and of those the ones whose tool point the free policy's field holds are
    counted; the free IK (closed form, not the rasterized field) reaches the same ones,
    to a frame (6 mm apart, the field's cell is 3 mm)."""
    t = np.linspace(0, 1, 101)
    x = np.linspace(0.3, 0.9, 101)
    path = CartesianPath(t, np.column_stack([x, np.zeros(101), np.full(101, GEOM.d1 - GEOM.l6)]))
    report = reach_report(ROBOT, solve_path(ROBOT, path, "fixed"))
    free = solve_path(ROBOT, path, "free")
    out_fixed = ~solve_path(ROBOT, path, "fixed").valid
    expected = int((out_fixed & free.valid).sum())
    assert 5 < expected < out_fixed.sum()           # some, not all: a real boundary
    assert abs(report.free_inside - expected) <= 1
    assert f"{report.free_inside} of them are within the tool's reach with the orientation " \
           "left to the arm (--orientation free)" in report.message()
    assert reach_report(ROBOT, free).free_inside == 0   # already free: nothing to suggest
    assert "--orientation free" not in reach_report(ROBOT, free).message()



def test_report_measures_only_the_frames_the_ik_cannot_serve(monkeypatch):
    from stx.adapters.motoman import workspace

    t = np.linspace(0, 1, 101)
    x = np.linspace(0.3, 0.9, 101)
    path = CartesianPath(t, np.column_stack([x, np.zeros(101), np.full(101, GEOM.d1 - GEOM.l6)]))
    result = solve_path(ROBOT, path, "fixed")
    report = reach_report(ROBOT, result)
    # the same worst distance as measuring every frame and zeroing the reachable ones
    outside = np.maximum(signed_distance(GEOM, GEOM.wrist_centres(result.targets,
                                                                  result.rotations), False), 0)
    outside[result.valid] = 0.0
    assert report.worst_frame == int(np.argmax(outside))
    assert report.worst_distance == float(outside.max())
    # a path the arm reaches everywhere never builds a distance field
    monkeypatch.setattr(workspace, "_CACHE", {})
    inside = solve_path(ROBOT, CartesianPath(t[:50], path.positions[:50]), "free")
    assert inside.valid.all()
    assert reach_report(ROBOT, inside).worst_distance == 0.0 and not workspace._CACHE

def big_circle(n=1500):
    t = np.linspace(0, 10, n)
    return CartesianPath(t, np.column_stack([0.5 * np.cos(t), 0.5 * np.sin(t), 0.3 * np.sin(2 * t)]))


@pytest.mark.parametrize("orientation", ["free", "fixed"])
def test_fit_workspace_shrinks_and_shifts_until_every_point_is_reached(orientation):
    path = big_circle()
    rot = rotation_about([0, 0, 1], 0.3)
    registration = Sim3(1.2, rot, [0.4, 0.0, 0.3])
    assert not solve_path(ROBOT, path.transformed(registration, "motoman"), orientation).ok
    adjusted, fit = fit_workspace(ROBOT, path, registration, orientation=orientation)
    moved = path.transformed(adjusted, "motoman")
    assert solve_path(ROBOT, moved, orientation).ok
    assert fit.after.unreachable == 0 and fit.before.unreachable > 0
    # only scale and translation change, as the report says
    np.testing.assert_allclose(adjusted.rotation, rot)
    assert adjusted.scale == pytest.approx(fit.scale_factor * 1.2)
    registered = registration.apply(path.positions)
    expected = fit.scale_factor * (registered - fit.centroid) + fit.centroid + fit.shift
    np.testing.assert_allclose(moved.positions, expected, atol=1e-12)
    assert 0 < fit.scale_factor <= 1 and fit.changed and "scaled by" in fit.message()
    # every point inside by about the margin
    free = orientation == "free"
    pts = moved.positions if free else GEOM.wrist_centres(
        moved.positions, np.broadcast_to(tool_down_rotation(ROBOT), (len(path), 3, 3)))
    assert signed_distance(GEOM, pts, free).max() <= -fit.margin + 1e-6


def test_fit_workspace_only_shifts_a_small_path_out_of_reach():
    t = np.linspace(0, 4, 400)
    small = CartesianPath(t, np.column_stack([0.05 * np.cos(t), 0.05 * np.sin(t), np.zeros(400)]))
    registration = Sim3(1.0, np.eye(3), [0.9, 0.0, 0.2])          # 0.9 m out: too far
    adjusted, fit = fit_workspace(ROBOT, small, registration, orientation="free")
    assert fit.scale_factor == 1.0
    assert fit.shift[0] < -0.1                                       # pulled in towards the base
    assert solve_path(ROBOT, small.transformed(adjusted, "motoman"), "free").ok
    # no further than it must: the farthest point just the margin inside, and 1 % less
    # shift leaves it short of that
    def deepest(shift):
        placed = Sim3(1.0, np.eye(3), registration.translation + shift)
        return signed_distance(GEOM, small.transformed(placed, "motoman").positions, True).max()

    assert deepest(fit.shift) == pytest.approx(-fit.margin, abs=1e-3)
    assert deepest(0.99 * fit.shift) > -fit.margin


def test_fit_workspace_moves_a_real_clip_no_further_than_the_ik_needs(shared_data):
    """CMU 07_05 as registered (free orientation): 24 of 517 frames out of reach, by at
    most 12.5 mm. The field's optimizer alone moved it 993 mm up; the fit moves it by
    what the field's margin and the IK need, and the IK reaches every frame there."""
    from stx.plugins.transfer import Transfer

    cmu = shared_data / "cmu"
    transfer = Transfer()
    recording = transfer.load(cmu / "07_05.amc", asf=cmu / "07.asf")
    source = transfer.source_platform(recording)
    registration, _ = transfer.chain(source, ROBOT)
    assert not solve_path(ROBOT, recording.path.transformed(registration, "motoman"), "free").ok
    adjusted, fit = fit_workspace(ROBOT, recording.path, registration, orientation="free")
    assert fit.scale_factor == 1.0
    assert 0.005 < np.linalg.norm(fit.shift) < 0.05
    assert solve_path(ROBOT, recording.path.transformed(adjusted, "motoman"), "free").ok


def test_fit_workspace_leaves_a_fitting_path_alone():
    t = np.linspace(0, 4, 200)
    small = CartesianPath(t, np.column_stack([0.05 * np.cos(t), 0.05 * np.sin(t), np.zeros(200)]))
    registration = Sim3(1.0, np.eye(3), [0.35, 0.0, 0.15])
    adjusted, fit = fit_workspace(ROBOT, small, registration, orientation="fixed")
    assert adjusted is registration and not fit.changed
    assert fit.message() == "the path fits the workspace as registered"


def test_fit_workspace_reports_an_impossible_margin():
    with pytest.raises(UnreachableError, match="no scale and shift"):
        fit_workspace(ROBOT, big_circle(200), Sim3(1.0, np.eye(3), [2.0, 0, 0]), margin=0.5)


def test_fit_workspace_asks_the_ik_where_the_field_cannot_see_the_wrist_limits():
    # A semicircle 0.5 m up, close to the S axis: every wrist centre lies inside the
    # workspace, but holding the tool straight down there bends B past its limit.
    t = np.linspace(0, 2, 101)
    high = CartesianPath(t, np.column_stack([0.15 + 0.05 * np.cos(np.pi * t),
                                             0.05 * np.sin(np.pi * t), np.full(101, 0.5)]))
    registration = Sim3(1.0, np.eye(3), np.zeros(3))
    first = reach_report(ROBOT, solve_path(ROBOT, high, "fixed"))
    assert first.unreachable == first.beyond_limits == 101
    assert first.blocking == (("b", 101),)                       # B, as the comment says
    assert "needs a joint beyond its limits ('b' at 101 of them)" in first.message()
    assert first.to_dict()["blocking"] == {"b": 101}
    down = np.broadcast_to(tool_down_rotation(ROBOT), (101, 3, 3))
    pts = GEOM.wrist_centres(high.positions, down)
    assert signed_distance(GEOM, pts, False).max() < -0.01            # the field sees no problem
    # one round of the field's fit (no margin growth) leaves them beyond the limits;
    # the IK's own verdict finishes the fit
    done = []
    adjusted, fit = fit_workspace(ROBOT, high, registration, orientation="fixed", rounds=1,
                                  progress=done.append)
    assert done[0] == 0.0 and done[-1] == 1.0 and done == sorted(done)
    moved = high.transformed(adjusted, "motoman")
    assert solve_path(ROBOT, moved, "fixed").ok and fit.after.unreachable == 0
    assert fit.before.beyond_limits == 101
    # the report still describes the applied similarity exactly
    np.testing.assert_allclose(adjusted.rotation, np.eye(3))
    assert 0 < fit.scale_factor <= 1 and adjusted.scale == pytest.approx(fit.scale_factor)
    expected = fit.scale_factor * (high.positions - fit.centroid) + fit.centroid + fit.shift
    np.testing.assert_allclose(moved.positions, expected, atol=1e-12)
    assert "beyond" in fit.message()


def test_with_the_orientation_free_the_report_does_not_suggest_freeing_it():
    """CMU 07_05 free: 2 points inside the workspace that no tool orientation within the
    limits serves. The message says so, and suggests --orientation free only where a
    policy holds the orientation."""
    free = ReachReport(517, 26, 0.0125, 427, "free", beyond_limits=2, blocking=(("u", 2),))
    held = ReachReport(517, 26, 0.0125, 427, "source", beyond_limits=2, blocking=(("u", 2),))
    assert "--orientation free" not in free.message()
    assert "no tool orientation there that keeps the joints within their limits ('u' at 2 " \
           "of them)" in free.message()
    assert "the source tool orientation there needs a joint beyond its limits" in held.message()
    assert held.message().endswith("--orientation free leaves the orientation open")
    assert free.message().startswith("24 of 517 points are out of the arm's reach")
    # with every point inside the workspace, the fit is still the way out (CMU 14_10 free:
    # 1 of 4239 points, which --fit-workspace serves); said once, and not where it is not
    inside = ReachReport(4239, 1, 0.0, 0, "free", beyond_limits=1, blocking=(("u", 1),))
    assert inside.message().endswith("('u' at 1 of them); --fit-workspace scales and shifts "
                                     "the path to where it does")
    assert "--fit-workspace" not in inside.message(suggest_fit=False)
    assert free.message().count("--fit-workspace") == 1


def test_a_fit_says_only_what_it_did_and_never_minus_zero():
    from stx.core.fitting import fit_words

    assert fit_words(0.5218, [-0.0664, 0.0242, -0.0661]) == \
        "scaled by 0.5218 about its centroid and shifted by (-66.4, 24.2, -66.1) mm"
    assert fit_words(0.1914, [-1e-6, 2e-5, -4e-5]) == "scaled by 0.1914 about its centroid"
    assert fit_words(0.99999, [-0.0006, 0.0016, 0.0182]) == "shifted by (-0.6, 1.6, 18.2) mm"
    assert fit_words(1.0, [0.0, -0.0, 0.0]) == "moved by less than 0.05 mm"
