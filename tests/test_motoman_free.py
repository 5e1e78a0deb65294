"""The ``free`` orientation policy of the HP3JC (issue 6, requirements 1-2): position-only
IK with a continuous joint path, far from the joint limits.

Real data: CMU clips through the registration chain human -> baxter -> motoman,
exactly as the transfer builds its target path. Continuity is judged against an
independent bound: for every step above 0.05 rad, the smallest largest-joint change
any pair of planar-wrist configurations (closed_form.planar_wrist_solutions, 2 degree
pitch grid, all arm branches, inside the limits) can make between the two frames.
"""

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from stx.adapters.motoman import MotomanHP3JC
from stx.adapters.motoman.closed_form import HP3JCGeometry, planar_wrist_solutions, within_limits
from stx.adapters.motoman.controller import MotomanController
from stx.adapters.motoman.bend_path import smooth_bend
from stx.adapters.motoman.free_path import _continuations, solve_free
from stx.adapters.motoman.grid_path import cheapest_path
from stx.adapters.motoman.planar_wrist import planar_arm
from stx.adapters.motoman.ik import solve_path

ROBOT = MotomanHP3JC()
GEOM = HP3JCGeometry(ROBOT)
LOWER, UPPER = ROBOT.limits.lower, ROBOT.limits.upper
CLIPS = ["13_17", "13_29", "14_20", "124_01", "14_10", "07_05"]


@pytest.fixture(scope="module")
def recorded(shared_data, tmp_path_factory):
    """clip name -> (its hand path in the human frame, the human -> HP3JC similarity)."""
    from stx.plugins.transfer import Transfer

    transfer = Transfer(store=tmp_path_factory.mktemp("stx_home"))
    human, motoman = transfer.registry.platform("human"), transfer.registry.platform("motoman")
    source2robot, _ = transfer.chain(human, motoman)
    cache = {}

    def load(clip):
        if clip not in cache:
            cmu = shared_data / "cmu"
            rec = transfer.load(cmu / f"{clip}.amc", asf=cmu / f"{clip.split('_')[0]}.asf")
            cache[clip] = rec.path, source2robot
        return cache[clip]

    return load


@pytest.fixture(scope="module")
def registered(recorded):
    """clip name -> its tool path in the HP3JC base frame (the transfer's target path)."""
    def path(clip):
        source, source2robot = recorded(clip)
        return source.transformed(source2robot, "motoman")

    return path


def least_steps(points, frames, pitches=180):
    """Per frame f: min over planar-wrist configurations a (frame f-1) and b (frame f),
    both inside the limits, of max |a - b| (rad). No joint path of that family can step
    less."""
    grid = np.linspace(-np.pi, np.pi, pitches, endpoint=False)
    need = np.unique(np.concatenate([frames - 1, frames]))
    q, reach = planar_wrist_solutions(GEOM, points[need], np.broadcast_to(grid, (len(need), pitches)))
    ok = reach & within_limits(GEOM, q, periodic=())
    family = {int(f): q[i][ok[i]] for i, f in enumerate(need)}
    out = []
    for f in frames:
        a, b = family[int(f) - 1], family[int(f)]
        out.append(np.abs(a[:, None] - b[None]).max(axis=2).min() if len(a) and len(b) else np.inf)
    return np.array(out)


def servable(points, pitches=720):
    """Frames some planar-wrist configuration reaches inside the limits (1/2 degree pitches)."""
    grid = np.broadcast_to(np.linspace(-np.pi, np.pi, pitches, endpoint=False), (len(points), pitches))
    q, reach = planar_wrist_solutions(GEOM, points, grid)
    return (reach & within_limits(GEOM, q, periodic=())).any(axis=(1, 2))


def smooth_motion(n, seed, fraction, planar):
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 30, n)
    q = (LOWER + UPPER) / 2 + (UPPER - LOWER) / 2 * fraction * np.sin(
        np.outer(t, rng.uniform(0.05, 0.3, 6)) + rng.uniform(0, 6, 6))
    if planar:
        q[:, [3, 5]] = 0.0
    return t, q


@pytest.mark.parametrize("clip", CLIPS)
def test_cmu_clip_free_path_is_continuous_exact_and_inside_the_limits(registered, clip):
    path = registered(clip)
    result = solve_path(ROBOT, path, "free")
    q, valid = result.q, result.valid
    assert result.jumps == () and result.to_dict()["reseeds"] == 0
    assert ((q >= LOWER) & (q <= UPPER)).all()                     # every frame, even unreached
    assert (q[:, [3, 5]] == 0).all()                                # the planar wrist
    assert result.position_error[valid].max() <= 1e-9              # 0.01 mm is required
    # every frame it leaves unreached, no planar-wrist configuration reaches either
    assert not servable(path.positions[~valid]).any()
    # steps above 0.05 rad come from the tool's own motion: within 3x of the least any
    # planar-wrist path can make there (a branch flip would be 10-1000x)
    steps = result.steps.max(axis=1)
    big = np.nonzero((steps > 0.05) & valid[1:] & valid[:-1])[0] + 1
    if big.size:
        assert (steps[big - 1] <= 3.0 * least_steps(path.positions, big)).all()
    margin = np.minimum(q[valid] - LOWER, UPPER - q[valid]).min(axis=0)
    assert (margin >= 0).all() and result.to_dict()["min_margin_fraction"] >= 0


@pytest.mark.parametrize("clip", ["14_20", "14_10"])
def test_a_clip_inside_the_workspace_sampled_at_480_hz_has_no_step_above_005(registered, clip):
    # The same motion sampled 4x as often: a continuous joint path's steps shrink with
    # the frame interval; a jump would not.
    path = registered(clip)
    t = np.linspace(path.t[0], path.t[-1], 4 * (len(path) - 1) + 1)
    points = CubicSpline(path.t, path.positions)(t)
    sol = solve_free(ROBOT, t, points)
    both = sol.valid[1:] & sol.valid[:-1]
    assert sol.jumps == () and sol.valid.mean() > 0.99
    assert np.abs(np.diff(sol.q, axis=0)).max(axis=1)[both].max() <= 0.05


def test_a_fitted_clip_over_the_base_reports_every_discontinuity(recorded):
    # --fit-workspace moves 13_29 (a third of it out of reach) over the robot's base:
    # the tool passes within centimetres of the S axis again and again, where the planar
    # wrist must turn S (and, beyond S's limits, change branch). Every step above
    # 0.5 rad must be a reported event; the points are all reached exactly.
    from stx.adapters.motoman.reach import fit_workspace

    source, source2robot = recorded("13_29")
    adjusted, _ = fit_workspace(ROBOT, source, source2robot, orientation="free")
    path = source.transformed(adjusted, "motoman")
    sol = solve_free(ROBOT, path.t, path.positions)
    assert sol.valid.all() and sol.position_error.max() < 1e-12
    steps = np.abs(np.diff(sol.q, axis=0)).max(axis=1)
    events = {e["frame"]: e for e in sol.jumps}
    assert set(np.nonzero(steps > 0.5)[0] + 1) <= set(events)
    rho = np.hypot(path.positions[:, 0], path.positions[:, 1])
    for f, e in events.items():
        assert e["size"] == pytest.approx(steps[f - 1])
        if e["kind"] == "s_axis":        # S follows the azimuth: never more than pi (no wrap)
            assert min(rho[f], rho[f - 1]) < GEOM.l6 and e["joint"] == "s"
            assert abs(sol.q[f, 0] - sol.q[f - 1, 0]) <= np.pi
    assert 0 < sum(e["kind"] == "reseed" for e in events.values()) < 0.01 * len(path)


def test_wrapping_moves_are_cut():
    # Two frames, one branch with states 0 and 1 per frame (columns: S, L, U). U at the
    # top of its range in frame 0, state 1 at the bottom in frame 1: 2*pi apart.
    points = np.array([[0.3, 0.0, 0.3], [0.3, 0.0, 0.3]])
    joints = np.zeros((2, 4, 2, 3))
    joints[0, :, :, 2] = UPPER[2] - 0.01
    joints[1, :, 0, 2] = UPPER[2] - 0.02
    joints[1, :, 1, 2] = LOWER[2] + 0.01
    crossing, (stay, below, above) = _continuations(GEOM, points, joints)
    assert not crossing.any()
    assert stay[1, :, 1].all() and below[1, :, 1].all() and not stay[1, :, 0].any()
    assert not above[1, :, 0].any() and not below[0].any()
    # S of the front branch wrapping past +-pi between frames: every move into it is cut
    points = np.array([[-0.3, 0.01, 0.3], [-0.3, -0.01, 0.3]])
    joints = np.zeros((2, 4, 2, 3))
    joints[:, :2, :, 0] = np.arctan2(points[:, 1], points[:, 0])[:, None, None]
    _, (stay, _, _) = _continuations(GEOM, points, joints)
    assert stay[1, :2].all()


def test_controller_report_keeps_the_transfer_keys(registered):
    path = registered("13_17")
    _, report = MotomanController(ROBOT).ik(path, "free", allow_unreachable=True)
    result = solve_path(ROBOT, path, "free")
    assert report["max_joint_step"] == pytest.approx(result.steps.max())
    assert report["unreachable_count"] == int((~result.valid).sum()) > 0
    assert 0.98 < report["reachable_fraction"] < 1.0 and report["worst_distance"] > 0
    assert report["reseeds"] == 0 and report["jumps"] == []


@pytest.mark.parametrize("planar", [True, False])
@pytest.mark.parametrize("seed", [0, 2, 4])
def test_a_known_smooth_motion_is_followed_without_jumps(seed, planar):
    # Tool points of a smooth joint motion inside the limits (seeds 0 and 2 pass within
    # 0.1 mm of the S axis): every point is reachable, so free mode must reach all of
    # them exactly, with steps of the order of the motion's own (<= 0.004 rad).
    t, q = smooth_motion(3000, seed, 0.4, planar)
    points = ROBOT.tool_positions(q)
    sol = solve_free(ROBOT, t, points)
    assert sol.valid.all() and sol.jumps == ()
    assert sol.position_error.max() < 1e-12
    assert np.abs(np.diff(sol.q, axis=0)).max() <= 0.05


def test_a_vertical_line_straight_ahead_keeps_s_at_zero():
    # Points in the plane y = 0 in front of the robot: S is their azimuth, 0, and the
    # planar wrist keeps R = T = 0.
    t = np.linspace(0, 4, 400)
    points = np.column_stack([np.full(400, 0.4), np.zeros(400), np.linspace(0.0, 0.4, 400)])
    sol = solve_free(ROBOT, t, points)
    assert sol.valid.all() and sol.jumps == ()
    assert (sol.q[:, [0, 3, 5]] == 0).all()
    assert np.abs(np.diff(sol.q, axis=0)).max() < 0.05


def test_a_line_over_the_s_axis_turns_s_once_and_reports_it():
    # y = 10 mm, x from +0.3 to -0.3: the azimuth sweeps 0 -> pi. The front branch
    # (S = azimuth) leaves S's +-165 degree range at x < -37 mm, the back branch
    # (S = azimuth - pi) is inside only for x < 37 mm: the planar wrist must change
    # branch where both serve, S moving by pi.
    n = 601
    x = np.linspace(0.3, -0.3, n)
    points = np.column_stack([x, np.full(n, 0.01), np.full(n, 0.3)])
    sol = solve_free(ROBOT, np.linspace(0, 6, n), points)
    assert sol.valid.all()
    (event,) = sol.jumps
    f = event["frame"]
    assert abs(x[f]) < 0.037 and abs(x[f - 1]) < 0.037
    assert event["joint"] == "s" and event["size"] == pytest.approx(np.pi, abs=0.1)
    assert {event["from"][:5], event["to"][:5]} == {"front", "back/"}
    assert event["deviation"] > 0
    # elsewhere S follows the azimuth, whose step is at most dx / y = 1 mm / 10 mm at the
    # closest approach; the other joints move little
    steps = np.delete(np.abs(np.diff(sol.q, axis=0)), f - 1, axis=0)
    assert steps[:, 0].max() <= 0.1 + 1e-6 and steps[:, 1:].max() < 0.05


def test_points_beyond_reach_are_flagged_and_the_rest_exact():
    # A straight line out to 0.75 m from the L axis and back, at the L axis height: the
    # tool reaches a2 + c + l6 = 0.6667 m (hand-derived from the link lengths).
    n = 400
    r = np.concatenate([np.linspace(0.35, 0.75, n // 2), np.linspace(0.75, 0.35, n // 2)])
    points = np.column_stack([r, np.zeros(n), np.full(n, GEOM.d1)])
    sol = solve_free(ROBOT, np.linspace(0, 4, n), points)
    reach = GEOM.a2 + GEOM.c + GEOM.l6
    assert reach == pytest.approx(0.6667, abs=1e-4)
    np.testing.assert_array_equal(sol.valid, r <= reach)
    assert sol.position_error[sol.valid].max() < 1e-12
    assert ((sol.q >= LOWER) & (sol.q <= UPPER)).all() and sol.jumps == ()


def test_start_configuration_selects_the_branch():
    # A circle at azimuth 50-70 degrees: front (S = azimuth) and back (S = azimuth - pi)
    # both inside S's range. Free mode prefers the front (S nearer mid-range); starting
    # from a back configuration keeps it on the back.
    t = np.linspace(0, 3, 300)
    az = np.radians(60 + 10 * np.sin(t))
    points = np.column_stack([0.3 * np.cos(az), 0.3 * np.sin(az), 0.3 + 0.05 * np.cos(t)])
    assert solve_free(ROBOT, t, points).branch[0] >> 2 == 0
    bends = np.linspace(LOWER[4], UPPER[4], 97)
    s, lu, gap = planar_arm(GEOM, points[:1], bends[None], True)
    configs = np.zeros((2, 97, 6))
    configs[..., 0], configs[..., 4] = s[0], bends
    configs[..., 1], configs[..., 2] = lu[:, 0, 0], lu[:, 1, 0]
    inside = ((configs >= LOWER) & (configs <= UPPER)).all(axis=-1) & (gap[0] <= 0)
    start = configs[inside][len(configs[inside]) // 2]          # a back configuration
    back = solve_free(ROBOT, t, points, start=start)
    assert (back.branch >> 2 == 1).all() and back.valid.all() and back.jumps == ()
    assert np.abs(back.q[0, 0] - start[0]) < 1e-12                 # S is fixed by the point


def test_planar_arm_puts_the_tool_on_the_point():
    rng = np.random.default_rng(4)
    q = rng.uniform(LOWER, UPPER, (500, 6))
    points = ROBOT.tool_positions(q)
    bend = rng.uniform(LOWER[4], UPPER[4], (500, 7))
    for back in (False, True):
        s, lu, gap = planar_arm(GEOM, points, bend, back)
        for down in (0, 1):
            joints = np.zeros((500, 7, 6))
            joints[..., 0] = s[:, None]
            joints[..., 1], joints[..., 2], joints[..., 4] = lu[down, 0], lu[down, 1], bend
            err = np.linalg.norm(ROBOT.tool_positions(joints) - points[:, None], axis=-1)
            assert err[gap <= 0].max() < 1e-12 and err[gap > 1e-9].min() > 0
    # With B = 0 the tool continues the forearm: the U axis to the tool point is
    # (a3, d4 + l6), so a point that far beyond the L link is at full stretch.
    stretched = GEOM.a2 + np.hypot(GEOM.a3, GEOM.d4 + GEOM.l6)
    points = np.array([[stretched, 0, GEOM.d1], [stretched + 0.01, 0, GEOM.d1]])
    _, lu, gap = planar_arm(GEOM, points, np.zeros((2, 1)), False)
    assert abs(gap[0, 0]) < 1e-12 and gap[1, 0] == pytest.approx(0.01)
    np.testing.assert_allclose(lu[0, :, 0, 0], lu[1, :, 0, 0], atol=1e-6)   # the elbows meet


def brute_force(node, step_cost, jump_cost):
    n, b, g = node.shape
    import itertools

    best = np.inf
    for path in itertools.product(range(b * g), repeat=n):
        total = sum(node[k, s // g, s % g] for k, s in enumerate(path))
        for k in range(1, n):
            (b0, i0), (b1, i1) = divmod(path[k - 1], g), divmod(path[k], g)
            total += 0.0 if (b0, i0) == (b1, i1) else (
                step_cost if b0 == b1 and abs(i0 - i1) == 1 else jump_cost)
        best = min(best, total)
    return best


@pytest.mark.parametrize("seed", range(6))
def test_cheapest_path_is_the_brute_force_optimum(seed):
    rng = np.random.default_rng(seed)
    node = rng.uniform(0, 1, (4, 2, 3))
    node[rng.uniform(size=node.shape) < 0.3] += 10.0                # some infeasible states
    states, jumps = cheapest_path(node, 0.2, 1.5)
    total = node[np.arange(4), states[:, 0], states[:, 1]].sum()
    for k in range(1, 4):
        same = states[k, 0] == states[k - 1, 0]
        d = abs(states[k, 1] - states[k - 1, 1])
        total += 1.5 if k in jumps else (0.2 if same and d == 1 else 0.0)
        if k not in jumps:
            assert same and d <= 1
    assert total == pytest.approx(brute_force(node, 0.2, 1.5))


def test_cheapest_path_jumps_only_around_an_infeasible_state():
    # One branch, grid of 5: frames 0-2 are free at index 0, frames 3-5 at index 4, and
    # only index 4 is affordable at frame 3: a jump (2) beats walking there (3 + 0.3).
    node = np.ones((6, 1, 5))
    node[:3, 0, 0] = 0.0
    node[3:, 0, 4] = 0.0
    node[3, 0, :4] = 100.0
    states, jumps = cheapest_path(node, 1.0, 2.0)
    assert list(jumps) == [3] and list(states[:, 1]) == [0, 0, 0, 4, 4, 4]
    # with a dearer jump (5), waiting at index 4 (3) beats walking there (3 + 0.3)
    states, jumps = cheapest_path(node, 0.1, 5.0)
    assert list(jumps) == [] and list(states[:, 1]) == [4] * 6


def test_cut_moves_force_a_jump():
    node = np.zeros((3, 1, 2))
    cuts = [np.zeros((3, 1, 2), dtype=bool) for _ in range(3)]
    cuts[0][2] = cuts[1][2] = cuts[2][2] = True              # nothing continues into frame 2
    states, jumps = cheapest_path(node, 0.5, 3.0, cuts=cuts)
    assert list(jumps) == [2]


def test_smoothing_is_the_least_squares_solution():
    rng = np.random.default_rng(1)
    n, mu = 40, 7.0
    target, weight = rng.normal(size=n), rng.uniform(0.5, 2.0, n)
    segment = np.repeat([0, 1], [25, 15])
    rows = [np.sqrt(weight)[:, None] * np.eye(n)]
    rhs = [np.sqrt(weight) * target]
    for i in range(n - 2):
        if segment[i] == segment[i + 2]:
            d = np.zeros(n)
            d[i:i + 3] = np.sqrt(mu) * np.array([1.0, -2.0, 1.0])
            rows.append(d[None])
            rhs.append([0.0])
    expected = np.linalg.lstsq(np.vstack(rows), np.concatenate(rhs), rcond=None)[0]
    np.testing.assert_allclose(smooth_bend(target, weight, mu, segment), expected, atol=1e-10)


def test_margin_is_close_to_the_best_any_b_gives():
    # On a path well inside the workspace every frame's margin equals the best any planar
    # B gives there, up to the grid and smoothing (0.02 of the range).
    t = np.linspace(0, 10, 1000)
    points = np.column_stack([0.35 + 0.1 * np.cos(t), 0.25 * np.sin(t), 0.1 + 0.05 * np.sin(2 * t)])
    sol = solve_free(ROBOT, t, points)
    span = UPPER - LOWER
    ours = (np.minimum(sol.q - LOWER, UPPER - sol.q) / span).min(axis=1)
    bends = np.linspace(LOWER[4], UPPER[4], 481)
    best = np.full(len(t), -1.0)
    for back in (False, True):
        s, lu, gap = planar_arm(GEOM, points, np.broadcast_to(bends, (len(t), 481)), back)
        for down in (0, 1):
            values = (s[:, None], lu[down, 0], lu[down, 1], bends[None])
            values = np.broadcast_arrays(*values)
            m = np.min([np.minimum(v - LOWER[j], UPPER[j] - v) / span[j]
                        for v, j in zip(values, (0, 1, 2, 4))], axis=0)
            best = np.maximum(best, np.where(gap <= 0, m, -1.0).max(axis=1))
    assert ours.min() >= best.min() - 0.02
    assert ours.min() > 0.1
