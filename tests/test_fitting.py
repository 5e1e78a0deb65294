"""The IK-verdict search behind --fit-workspace (core/fitting.py), against a ball-shaped
workspace whose best fit is known in closed form."""

import numpy as np
import pytest

from stx.core import CartesianPath, Sim3, UnreachableError
from stx.core.fitting import REFINE_STEPS, STEPS, IKFit, Reach, adjusted, fit_by_ik

CENTRE, RADIUS = np.array([0.5, 0.0, 0.3]), 0.2


def ball(path) -> Reach:
    """The 'IK' of a robot that reaches exactly the ball of RADIUS about CENTRE."""
    outside = np.linalg.norm(path.positions - CENTRE, axis=1) - RADIUS
    return Reach(len(path), int((outside > 0).sum()), float(max(outside.max(), 0.0)))


def ellipse(n=100):
    t = np.linspace(0, 2 * np.pi, n)
    return CartesianPath(t, np.column_stack([0.4 * np.cos(t), 0.1 * np.sin(t), np.zeros(n)]))


def long_ellipse():
    """The ellipse of 1,200 frames (the search then looks at every 10th), registered
    0.32 m from CENTRE: (registration, registered(sim) -> path, registered points (1200, 3))."""
    path = ellipse(1200)
    registration = Sim3(1.0, np.eye(3), [0.2, 0.1, 0.0])
    return (registration, lambda sim: path.transformed(sim, "robot"),
            registration.apply(path.positions))


def test_the_largest_scale_at_the_workspace_centre_by_hand():
    path = ellipse()
    registration = Sim3(1.0, np.eye(3), [0.2, 0.1, 0.0])      # centroid 0.32 m from CENTRE
    registered = lambda sim: path.transformed(sim, "robot")    # noqa: E731
    assert not ball(registered(registration)).ok
    sim, fit = fit_by_ik(ball, registered, registration, CENTRE)
    # moved all the way to the centre, it fits once its farthest point from its centroid
    # is RADIUS away (0.4 m half-axis, the centroid 4 mm off the middle: t = 0 and 2 pi)
    points = registration.apply(path.positions)
    best = RADIUS / np.linalg.norm(points - points.mean(axis=0), axis=1).max()
    assert best - 2.0 ** -STEPS <= fit.scale_factor <= best
    assert ball(registered(sim)).ok and fit.after.ok and fit.before.unreachable > 0
    np.testing.assert_allclose(fit.centroid + fit.shift, CENTRE, atol=1e-12)
    # the report is the similarity applied: x -> alpha (T(x) - centroid) + centroid + shift
    expected = fit.scale_factor * (registration.apply(path.positions) - fit.centroid) \
        + fit.centroid + fit.shift
    np.testing.assert_allclose(registered(sim).positions, expected, atol=1e-12)
    assert sim.allclose(adjusted(registration, fit.scale_factor, fit.centroid, fit.shift))
    np.testing.assert_allclose(sim.rotation, registration.rotation)


def test_a_path_that_fits_is_left_alone():
    path = ellipse()
    registration = Sim3(0.4, np.eye(3), CENTRE)
    sim, fit = fit_by_ik(ball, lambda s: path.transformed(s, "robot"), registration, CENTRE)
    assert fit.scale_factor == 1.0 and not np.any(fit.shift) and sim.allclose(registration)


def test_no_fit_names_the_robot_and_the_hint():
    path = ellipse()
    nowhere = lambda p: Reach(len(p), len(p), 1.0)            # noqa: E731
    with pytest.raises(UnreachableError, match="does not fit arm's workspace even shrunk 256 "
                                               "times at its centre; try this"):
        fit_by_ik(nowhere, lambda s: path.transformed(s, "robot"), Sim3.identity(), CENTRE,
                  "arm", "; try this")


def test_the_search_asks_reaches_and_takes_the_report_it_is_given():
    path = ellipse()
    registration = Sim3(1.0, np.eye(3), [0.2, 0.1, 0.0])
    registered = lambda sim: path.transformed(sim, "robot")    # noqa: E731
    asked, solved = [], []

    def reaches(p):
        asked.append(1)
        return ball(p).ok

    def solve(p):
        solved.append(1)
        return ball(p)

    known = ball(registered(registration))
    done = []
    sim, fit = fit_by_ik(solve, registered, registration, CENTRE, reaches=reaches, before=known,
                         progress=done.append)
    assert done[0] == 0.0 and done[-1] == 1.0 and done == sorted(done)
    assert not solved and len(asked) > STEPS             # every question went to reaches
    assert fit.before is known and fit.after.ok
    plain, plain_fit = fit_by_ik(ball, registered, registration, CENTRE)
    assert sim.allclose(plain) and plain_fit.scale_factor == fit.scale_factor


def test_a_workspace_with_a_hole_fits_the_largest_scale_that_clears_it():
    """An arm reaches a shell, not a ball: nothing within 0.1 m of CENTRE (its base),
    nothing beyond 0.21 m. A circle of radius 0.4 m about CENTRE fits shrunk by 0.25 to
    0.525 (by hand), not when shrunk to nearly a point: the largest factor wins."""
    t = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    path = CartesianPath(t, np.column_stack([0.4 * np.cos(t), 0.4 * np.sin(t), np.zeros(200)]))
    registration = Sim3(1.0, np.eye(3), CENTRE)

    def shell(p) -> Reach:
        r = np.linalg.norm(p.positions - CENTRE, axis=1)
        out = np.maximum(r - 0.21, 0.1 - r)
        return Reach(len(p), int((out > 0).sum()), float(max(out.max(), 0.0)))

    sim, fit = fit_by_ik(shell, lambda s: path.transformed(s, "robot"), registration, CENTRE)
    assert 0.525 - 0.25 * 2.0 ** -STEPS <= fit.scale_factor <= 0.525
    assert shell(path.transformed(sim, "robot")).ok and not np.any(fit.shift)


def test_a_path_the_subsample_misses_is_searched_on_the_whole_path():
    """An IK whose verdict depends on the frames before (Baxter's, warm-started from the
    previous frame; CMU 14_20 with the hand's orientation): asked about the subsample
    (every 10th of 1,200 frames) it reaches none of it, at any scale; along the whole
    path it reaches the ball. The fit is the ball's best scale at its centre (as in the
    first test, by hand), not an error."""
    registration, registered, points = long_ellipse()
    best = RADIUS / np.linalg.norm(points - points.mean(axis=0), axis=1).max()
    lengths = []

    def robot(p) -> Reach:
        lengths.append(len(p))
        if len(p) < 1200:
            return Reach(len(p), len(p), 1e-3)
        return ball(p)

    sim, fit = fit_by_ik(robot, registered, registration, CENTRE)
    assert best - 2.0 ** -STEPS <= fit.scale_factor <= best
    assert robot(registered(sim)).ok and fit.after.ok
    np.testing.assert_allclose(fit.centroid + fit.shift, CENTRE, atol=1e-12)
    assert lengths[1] == 120                  # the subsample was asked first
    # an IK that declares its verdicts frame-wise (a closed form) is taken at its word
    # on the subsample: no fit, and no question about the whole path but the first
    lengths.clear()
    with pytest.raises(UnreachableError, match="even shrunk 256 times"):
        fit_by_ik(robot, registered, registration, CENTRE, frame_wise=True)
    assert lengths.count(1200) == 1 and lengths[0] == 1200


def test_a_frame_between_the_subsample_s_is_fitted_by_bisecting_on_the_whole_path():
    # 1,200 frames: the search looks at every 10th. Frame 5 (not among them) is out of
    # reach unless the path is shrunk to half the scale the ball alone allows, wherever
    # it is moved: the fit must be that half scale (within the bisection's resolution).
    registration, registered, points = long_ellipse()
    tight = 0.5 * RADIUS / np.linalg.norm(points - points.mean(axis=0), axis=1).max()
    span = np.linalg.norm(points[5] - points[600])

    def robot(p) -> Reach:
        reach = ball(p)
        if len(p) == 1200 and np.linalg.norm(p.positions[5] - p.positions[600]) > tight * span:
            return Reach(len(p), reach.unreachable + 1, max(reach.worst_distance, 1e-3))
        return reach

    sim, fit = fit_by_ik(robot, registered, registration, CENTRE)
    assert robot(registered(sim)).ok
    assert tight * (1 - 2.0 ** -STEPS) <= fit.scale_factor <= tight * (1 + 1e-12)


def test_a_path_that_fits_unshrunk_is_moved_no_further_than_it_must():
    """A circle of radius 0.05 m whose centre is 0.4 m from the ball's: it fits whole
    once its centre is within RADIUS - 0.05 = 0.15 m, i.e. 0.625 of the way (by hand)."""
    t = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    circle = np.column_stack([0.05 * np.cos(t), 0.05 * np.sin(t), np.zeros_like(t)])
    path = CartesianPath(t, circle)
    registration = Sim3(1.0, np.eye(3), CENTRE + [0.4, 0.0, 0.0])
    sim, fit = fit_by_ik(ball, lambda s: path.transformed(s, "robot"), registration, CENTRE)
    moved = np.linalg.norm(fit.shift) / 0.4
    assert fit.scale_factor == 1.0
    # the bisection between the grid's 0.5 and 0.75 resolves 0.25 / 2**STEPS
    assert 0.625 - 1e-12 <= moved <= 0.625 + 0.25 * 2.0 ** -STEPS
    assert ball(path.transformed(sim, "robot")).ok


def test_a_shrunk_path_is_moved_no_further_than_its_scale_needs():
    """A robot that reaches the ball but no path larger than CAP of the ellipse's size (as
    a held tool orientation can limit it). Every shift from 0.75 of the way on takes the
    largest scale the cap allows; the fit moves the path the least fraction of the way
    at which the ball holds it at that scale: by brute force over fractions, to the
    bisection's resolution (0.25 / 2**STEPS), not the grid's 0.75."""
    cap = 0.25
    path = ellipse()
    registration = Sim3(1.0, np.eye(3), [0.2, 0.1, 0.0])
    registered = lambda sim: path.transformed(sim, "robot")    # noqa: E731
    points = registration.apply(path.positions)
    centroid = points.mean(axis=0)
    size = np.linalg.norm(points - centroid, axis=1).max()

    def robot(p) -> Reach:
        reach = ball(p)
        too_big = np.linalg.norm(p.positions - p.positions.mean(axis=0), axis=1).max() \
            > cap * size * (1 + 1e-12)
        return Reach(len(p), reach.unreachable + int(too_big), reach.worst_distance)

    sim, fit = fit_by_ik(robot, registered, registration, CENTRE)
    assert cap - 0.1 * 2.0 ** -STEPS <= fit.scale_factor <= cap
    fractions = np.linspace(0.5, 0.75, 20001)
    inside = [np.linalg.norm(fit.scale_factor * (points - centroid) + centroid
                             + f * (CENTRE - centroid) - CENTRE, axis=1).max() <= RADIUS
              for f in fractions]
    least = fractions[int(np.argmax(inside))]
    assert 0.5 < least < 0.74                                # short of the grid's 0.75
    moved = np.linalg.norm(fit.shift) / np.linalg.norm(CENTRE - centroid)
    assert least - 1.25e-5 <= moved <= least + 0.25 * 2.0 ** -STEPS
    assert robot(registered(sim)).ok


def test_the_least_shift_is_found_on_the_whole_path_when_frames_between_need_more():
    """As above, with 1,200 frames (the search looks at every 10th) and frame 5, the
    farthest from the ball's centre, held to 0.17 m of it: at the least shift the
    subsample allows (0.625 of the way: 0.2 m) it is out, at the grid's 0.75 (0.15 m) in.
    The fit keeps the whole scale and moves the path as far as frame 5 needs, by hand:
    |(0.4 (1 - f) + 0.05 cos t5, 0.05 sin t5)| = 0.17, found by bisecting on the whole
    path between the two (REFINE_STEPS times)."""
    t = np.linspace(0, 2 * np.pi, 1200, endpoint=False)
    circle = np.column_stack([0.05 * np.cos(t), 0.05 * np.sin(t), np.zeros_like(t)])
    path = CartesianPath(t, circle)
    registration = Sim3(1.0, np.eye(3), CENTRE + [0.4, 0.0, 0.0])

    def robot(p) -> Reach:
        reach = ball(p)
        if len(p) == 1200 and np.linalg.norm(p.positions[5] - CENTRE) > 0.17:
            return Reach(len(p), reach.unreachable + 1, max(reach.worst_distance, 1e-3))
        return reach

    sim, fit = fit_by_ik(robot, lambda s: path.transformed(s, "robot"), registration, CENTRE)
    assert fit.scale_factor == 1.0
    least = 1 - (np.sqrt(0.17 ** 2 - (0.05 * np.sin(t[5])) ** 2) - 0.05 * np.cos(t[5])) / 0.4
    assert 0.69 < least < 0.71                               # between 0.625 and the grid's 0.75
    moved = np.linalg.norm(fit.shift) / 0.4
    assert least - 1e-12 <= moved <= least + (0.75 - 0.625) * 2.0 ** -REFINE_STEPS
    assert robot(path.transformed(sim, "robot")).ok
    np.testing.assert_allclose(np.cross(fit.shift, [1.0, 0.0, 0.0]), 0.0, atol=1e-12)


def test_of_several_centres_the_smallest_shift_that_keeps_the_scale_wins():
    """A ball-shaped robot that also cannot go below z = 0.25 m. A circle of radius 0.05 m
    at z = 0.2, 0.1 m beside the ball's centre (0.5, 0, 0.3): towards the centre it must
    go half way, (-0.05, 0, 0.05) m; straight up only 0.05 m. Offered both, the fit
    keeps the whole scale and rises straight up."""
    t = np.linspace(0, 2 * np.pi, 100, endpoint=False)
    circle = np.column_stack([0.05 * np.cos(t), 0.05 * np.sin(t), np.zeros_like(t)])
    path = CartesianPath(t, circle)
    registration = Sim3(1.0, np.eye(3), [0.6, 0.0, 0.2])
    registered = lambda sim: path.transformed(sim, "robot")    # noqa: E731

    def robot(p) -> Reach:
        reach = ball(p)
        low = int((p.positions[:, 2] < 0.25 - 1e-9).sum())
        return Reach(len(p), max(reach.unreachable, low), reach.worst_distance)

    _, alone = fit_by_ik(robot, registered, registration, CENTRE)
    np.testing.assert_allclose(alone.shift, [-0.05, 0.0, 0.05], atol=0.1 * 2.0 ** -STEPS)
    up = np.array([0.6, 0.0, 0.25])
    sim, fit = fit_by_ik(robot, registered, registration, np.array([CENTRE, up]))
    assert fit.scale_factor == 1.0
    np.testing.assert_allclose(fit.shift, [0.0, 0.0, 0.05], atol=1e-12)
    assert robot(registered(sim)).ok


def test_where_a_controller_s_own_fit_finds_nothing_the_ik_s_verdicts_are_asked():
    """On the HP3JC, CMU 14_10 with the hand's own orientation: its distance-field fit finds
    no scale (the wrist limits it cannot see); the IK bisection finds 0.19. Here a controller
    whose own fit always gives up, around the real HP3JC IK, on a path out of its reach."""
    from stx.adapters.human.demo import builtin_demonstration
    from stx.plugins.fit import fit_path
    from stx.plugins.registry import load_registry

    registry = load_registry()
    motoman = registry.platform("motoman")
    real = registry.controller(motoman)

    class GivesUp:
        platform = motoman
        ik = staticmethod(real.ik)

        def fit_workspace(self, *args, **options):
            raise UnreachableError("no scale and shift found")

    demo = builtin_demonstration().path
    far = CartesianPath(demo.t, demo.positions * 3.0 + [0.3, 0.0, 0.0])
    registered = lambda sim: far.transformed(sim, "motoman")   # noqa: E731
    controller = GivesUp()
    sim, fit = fit_path(controller, controller, far, registered, Sim3.identity(), "free")
    assert isinstance(fit, IKFit) and fit.before.unreachable == len(far) and fit.after.ok
    assert real.ik(registered(sim), orientation="free")[1]["unreachable_count"] == 0


def test_when_neither_fit_finds_one_the_error_gives_the_controller_s_reason():
    from stx.plugins.fit import fit_path

    class Nowhere:
        class platform:  # noqa: N801 - what fit_path reads of a platform
            name = "arm"

            @staticmethod
            def potential_trajectories(n, samples, seed=0):
                return np.tile(CENTRE, (n, samples, 1))

        def ik(self, path, orientation="free", allow_unreachable=False):
            return None, {"unreachable_count": len(path), "worst_distance": 1.0}

        def fit_workspace(self, *args, **options):
            raise UnreachableError("the field says: 3 of 9 points stay out")

    path, robot = ellipse(), Nowhere()
    with pytest.raises(UnreachableError, match="^the field says: 3 of 9 points stay out; nor "
                                               "does bisection with the IK find one$"):
        fit_path(robot, robot, path, lambda s: path.transformed(s, "robot"), Sim3.identity(),
                 "free")
