"""The cell (--cell): a box in the robot's base frame the arm must stay inside.

Geometry by hand: the HP3JC at zero angles has its L axis d1 = 157 mm above
the base origin, its U axis 260 mm above that, the forearm 30 mm higher
(z = 0.447 m) and the tool point 270 + 135 = 405 mm out along x
(reference/hp3jc.md, the thesis's corrected Table 4.1).
"""

import json

import numpy as np
import pytest

from clihelpers import assert_one_line_error, run
from stx.core import CartesianPath, UnreachableError
from stx.core.cell import Cell, check_program, checked_points
from stx.core.deviation import dense_joint_path
from stx.core.errors import InputError, LimitError
from stx.core.fitting import workspace_centre
from stx.plugins.cell_ik import CellIK
from stx.plugins.registry import load_registry
from stx.plugins.transfer import Transfer

LEARN = {"n_trajectories": 1000}


@pytest.fixture(scope="module")
def registry():
    return load_registry()


@pytest.fixture(scope="module")
def motoman(registry):
    return registry.platform("motoman")


@pytest.fixture(scope="module")
def home(tmp_path_factory):
    return tmp_path_factory.mktemp("stx_home")


def test_bounds_parse_and_a_repeated_side_keeps_the_tighter():
    cell = Cell.parse(["z>=0", "x<=0.6", "z >= 0.05", "Y<=-0.1"])
    assert cell.lower.tolist() == [-np.inf, -np.inf, 0.05]
    assert cell.upper.tolist() == [0.6, -0.1, np.inf]
    assert cell.describe() == "x <= 0.6 m, y <= -0.1 m, z >= 0.05 m"
    assert cell.to_dict() == {"lower": [None, None, 0.05], "upper": [0.6, -0.1, None]}


@pytest.mark.parametrize("text", ["z>0", "q>=1", "z>=", "z>=abc", "z>=inf", "z=>0", "z>=0 m"])
def test_a_bound_that_does_not_parse_is_named(text):
    with pytest.raises(InputError, match=f"--cell: '{text}' is not a bound like z>=0.02"):
        Cell.parse([text])


def test_an_empty_cell_is_refused():
    with pytest.raises(InputError, match="the cell is empty: z >= 1 and z <= 0 m"):
        Cell.parse(["z>=1", "z<=0"])
    # narrower than the arm's clearance on both sides: named in the user's bounds, not
    # as the empty box the clearance would leave (x >= 0.002 and x <= -0.002)
    with pytest.raises(InputError, match=r"--cell: the cell is 0.003 m wide along x \(x >= 0 m, "
                                         r"x <= 0.003 m\); the arm is kept 2 mm inside its "
                                         r"sides, so it must be 4 mm wide at least"):
        Cell.parse(["x>=0", "x<=0.003"]).shrunk(0.002)
    assert Cell.parse(["x>=0", "x<=0.004"]).shrunk(0.002).upper[0] == 0.002


def test_distance_outside_the_box_by_hand():
    cell = Cell([0, 0, 0], [0.5, 3, 1])
    points = np.array([[1, 2, 3], [0.25, 1, 0.5], [-0.3, 4, 0.5]])
    assert cell.outside(points) == pytest.approx([np.hypot(0.5, 2), 0.0, np.hypot(0.3, 1)])
    assert cell.contains(points).tolist() == [False, True, False]
    assert cell.shrunk(0.1).outside([[0.45, 1, 0.5]]) == pytest.approx([0.05])


def test_push_moves_the_bounding_box_inside_no_further():
    cell = Cell([0, -1, 0], [1, 1, np.inf])
    points = np.array([[0.2, -0.5, -0.3], [0.9, 0.5, 0.1]])
    np.testing.assert_allclose(cell.push(points), [0.0, 0.0, 0.3])
    np.testing.assert_allclose(cell.push(points + [0.5, 0, 0.4]), [-0.4, 0.0, 0.0])
    # wider than the cell along x: centred on it
    np.testing.assert_allclose(cell.push([[-0.5, 0, 0.5], [1.3, 0, 0.5]]), [0.1, 0.0, 0.0])
    assert not cell.push([[0.5, 0, 0.5]]).any()
    with np.errstate(all="raise"):  # open sides never meet in inf - inf
        np.testing.assert_allclose(Cell.parse(["x>=0", "x<=1"]).push([[-0.5, 0, 0], [1.3, 0, 0]]),
                                   [0.1, 0.0, 0.0])


def test_the_points_checked_are_those_the_joints_move(motoman, registry):
    # S and L lie on the S axis (a1 = 0): no joint moves them; every later joint and the tool
    assert checked_points(motoman)[0] == ["u", "r", "b", "t", "tool"]
    # Baxter's s1 sits 69 mm off the s0 axis, so s0 moves it
    assert checked_points(registry.platform("baxter"))[0] == ["s1", "e0", "e1", "w0", "w1", "w2",
                                                              "tool"]


def test_the_hp3jc_at_zero_angles_by_hand(motoman):
    q = np.zeros((2, 6))
    report = Cell.parse(["x<=0.4"]).check(motoman, q)
    assert (report.outside, report.worst_point) == (2, "tool")
    assert report.worst_distance == pytest.approx(0.405 - 0.4, abs=1e-12)
    # the forearm at z = 0.157 + 0.260 + 0.030: R is the first joint of it
    high = Cell.parse(["z<=0.43"]).check(motoman, q)
    assert high.worst_point == "r" and high.worst_distance == pytest.approx(0.447 - 0.43, abs=1e-12)
    assert Cell.parse(["z>=0.2", "x<=0.41"]).check(motoman, q).ok
    # kept 10 mm inside: the tool at x = 0.405 is then 5 mm too far
    near = Cell.parse(["x<=0.41"]).check(motoman, q, clearance=0.01)
    assert near.outside == 2 and near.worst_distance == pytest.approx(0.005, abs=1e-12)
    assert "kept 10 mm inside" in near.message()


def test_dense_joint_path_keeps_the_points_and_steps_at_most_2_mrad():
    q = np.array([[0.0, 0.0], [0.01, -0.003], [0.01, -0.003], [0.011, 0.5]])
    dense, index = dense_joint_path(q)
    assert np.abs(np.diff(dense, axis=0)).max() <= 0.002 + 1e-15
    starts = np.searchsorted(index, np.arange(len(q)))
    assert np.array_equal(dense[starts], q)  # each point of q is the first sample of its move
    assert index[-1] == 3 and (np.diff(index) >= 0).all()


def test_a_move_between_points_inside_can_leave_the_cell(motoman):
    # S swings from -1 to +1 rad: the tool at x = 0.405 cos(S) is at 0.219 m at both ends
    # but 0.405 m half way, 55 mm beyond x <= 0.35
    q = np.zeros((2, 6))
    q[:, 0] = [-1.0, 1.0]
    cell = Cell.parse(["x<=0.35"])
    assert cell.check(motoman, q).ok
    with pytest.raises(LimitError, match="program point 0 or the move after it takes motoman's "
                                         r"tool point 55.0 mm out of the cell \(x <= 0.35 m\)"):
        check_program(motoman, q, cell)
    assert check_program(motoman, q, None) is None


def test_the_workspace_centre_inside_a_cell(motoman):
    floor = Cell.parse(["z>=0.3"])
    centre = workspace_centre(motoman, floor)
    assert centre[2] >= 0.3 and centre[2] > workspace_centre(motoman)[2]
    with pytest.raises(UnreachableError, match=r"the cell \(z >= 2 m\) holds none of motoman"):
        workspace_centre(motoman, Cell.parse(["z>=2"]))


def test_cell_ik_counts_the_frames_that_leave_the_cell(registry, motoman):
    controller = registry.controller(motoman)
    t = np.linspace(0, 1, 11)
    positions = np.column_stack([np.full(11, 0.4), np.zeros(11), np.linspace(0.05, -0.05, 11)])
    path = CartesianPath(t, positions, None, "motoman")
    ik = CellIK(controller, Cell.parse(["z>=0"]))
    # z = 0.05 ... -0.05: the frames at z < 0.002 (kept 2 mm inside) are out
    with pytest.raises(UnreachableError, match=r"6 of 11 frames take motoman's arm out of the cell "
                                               r"\(z >= 0 m, kept 2 mm inside\): worst 52.0 mm"):
        ik.ik(path, orientation="fixed")
    _, report = ik.ik(path, orientation="fixed", allow_unreachable=True)
    assert report["unreachable_count"] == 6 and report["cell"]["worst_frame"] == 10
    assert report["reachable_fraction"] == pytest.approx(5 / 11)
    _, inside = CellIK(controller, Cell.parse(["z>=-0.1"])).ik(path, orientation="fixed")
    assert inside["unreachable_count"] == 0 and inside["cell"]["outside"] == 0


def test_cell_ik_reaches_gives_the_verdict_of_its_ik(registry):
    """On Baxter (a controller with its own ``reaches``): a path inside the cell, one the
    arm reaches but that leaves the cell, and one beyond the arm: ``reaches`` says what
    ``ik`` does (the fit's yes-or-no questions; it stops at the first frame out of reach)."""
    baxter = registry.platform("baxter")
    ik = CellIK(registry.controller(baxter), Cell.parse(["z>=0.1"]))
    t = np.linspace(0, 1, 21)
    tool = baxter.tool_positions(baxter.home)

    def line(dz, dx=0.0):
        return CartesianPath(t, tool + np.outer(np.linspace(0, 1, 21), [dx, 0.0, dz]), None,
                             "baxter")

    assert tool[2] > 0.2
    for path, inside in ((line(0.05), True), (line(-(tool[2] - 0.05)), False),
                         (line(0.0, 1.5), False)):
        _, report = ik.ik(path, orientation="free", allow_unreachable=True)
        assert (report["unreachable_count"] == 0) == inside
        assert ik.reaches(path, orientation="free") == inside


def test_the_writers_refuse_a_motion_that_leaves_the_cell(registry, motoman, tmp_path):
    from stx.core.trajectory import JointTrajectory

    q = np.zeros((3, 6))
    q[:, 0] = [-1.0, 0.0, 1.0]
    job = JointTrajectory(np.array([0.0, 2.0, 4.0]), q, motoman.joint_names)
    # the middle sample lies on the joint move between the others: the job keeps only the
    # ends, and it is that one move from job point 0 that is checked
    with pytest.raises(LimitError, match="job point 0 or the move after it takes motoman's tool "
                                         "point 55.0 mm out"):
        registry.controller(motoman).write(job, tmp_path / "OUT.JBI", cell=Cell.parse(["x<=0.35"]))
    baxter = registry.platform("baxter")
    qb = np.tile(baxter.home, (3, 1))
    qb[:, 0] = [-0.5, 0.0, 0.5]
    x = baxter.tool_positions(qb)[:, 0]
    playback = JointTrajectory(np.array([0.0, 2.0, 4.0]), qb, baxter.joint_names)
    with pytest.raises(LimitError, match="takes baxter's tool point"):
        registry.controller(baxter).write(playback, tmp_path / "out.csv",
                                          cell=Cell.parse([f"x<={x.min() - 0.01}"]))
    assert list(tmp_path.iterdir()) == []  # nothing half-written


def test_transfer_into_a_cell_fails_then_fits_and_the_job_stays_inside(home, tmp_path, registry):
    """The built-in demonstration dips 15 mm below the HP3JC's base plane (z = 0)."""
    t = Transfer(store=home, dictionary_params=LEARN)
    demo = t.load()
    floor = Cell.parse(["z>=0"])
    with pytest.raises(UnreachableError, match=r"frames take motoman's arm out of the cell "
                                               r"\(z >= 0 m, kept 2 mm inside\)"):
        t.run(demo, "motoman", tmp_path / "DEMO.JBI", cell=floor)
    assert not list(tmp_path.iterdir())
    result = t.run(demo, "motoman", tmp_path / "DEMO.JBI", cell=floor, fit_workspace=True)
    report = result.report
    assert report["reachable_fraction"] < 1.0 and report["cell"]["outside"] == 0
    fit = report["fit_workspace"]
    assert "inside the cell (z >= 0 m)" in fit["message"]
    # the whole scale, lifted straight up until the lowest point is 2 mm above the plane
    plain = t.run(demo, "motoman", tmp_path / "PLAIN.JBI")
    lowest = plain.target_path.positions[:, 2].min()
    assert fit["scale_factor"] == 1.0 and lowest < 0
    np.testing.assert_allclose(fit["shift"], [0.0, 0.0, 0.002 - lowest], atol=2e-6)
    # only scale and translation were adjusted: the rotation is the registration's
    assert np.allclose(fit["transform"]["rotation"], plain.report["transform"]["rotation"])
    assert plain.report["time_scale"] > 0 and report["max_deviation"] < 2e-3
    # independently: the job read back, its joint moves densely, FK of every moving point
    motoman = registry.platform("motoman")
    q = registry.controller(motoman).read(tmp_path / "DEMO.JBI").positions
    dense, _ = dense_joint_path(q, 0.001)
    frames = motoman.fk_all(dense)[:, 2:, :3, 3]
    assert frames[..., 2].min() >= 0.0
    assert motoman.tool_positions(registry.controller(motoman).read(
        tmp_path / "PLAIN.JBI").positions)[:, 2].min() < -0.01  # without the cell it went below


def test_cli_cell_on_transfer_and_verify(home, tmp_path):
    env = {"STX_HOME": str(home)}
    learn = ["--trajectories", "1000"]
    bad = run("transfer", "--to", "motoman", "--cell", "z>0", *learn, "-o", tmp_path / "A.JBI",
              env=env)
    assert_one_line_error(bad, 2, "--cell: 'z>0' is not a bound")
    plain = run("transfer", "--to", "motoman", *learn, "-o", tmp_path / "A.JBI", env=env)
    assert plain.exit_code == 0, plain.stderr
    out = run("transfer", "--to", "motoman", "--cell", "z>=0", *learn, "-o", tmp_path / "B.JBI",
              env=env)  # the store is warm now: the error is the only line
    assert_one_line_error(out, 1, "frames take motoman's arm out of the cell")
    assert not (tmp_path / "B.JBI").exists()
    verified = run("verify", tmp_path / "A.JBI", "--to", "motoman", "--cell", "z>=0", "--json",
                   "--plot", tmp_path / "verify.png")
    assert verified.exit_code == 1
    assert (tmp_path / "verify.png").read_bytes().startswith(b"\x89PNG")
    data = json.loads(verified.stdout)
    assert not data["ok"] and data["cell"]["outside"] > 0
    assert {v["kind"] for v in data["violations"]} == {"cell"}
    assert data["cell"]["worst_distance"] == pytest.approx(
        max(v["value"] for v in data["violations"]))
    fitted = run("transfer", "--to", "motoman", "--cell", "z>=0", "--fit-workspace", *learn,
                 "-o", tmp_path / "B.JBI", "--plot", tmp_path / "cell.png", env=env)
    assert fitted.exit_code == 0, fitted.stderr
    assert "inside the cell (z >= 0 m) at all" in fitted.stdout
    assert (tmp_path / "cell.png").read_bytes().startswith(b"\x89PNG")  # with the floor drawn
    assert run("verify", tmp_path / "B.JBI", "--to", "motoman", "--cell", "z>=0").exit_code == 0


def test_a_far_path_is_fitted_into_a_box_on_baxter(home, tmp_path, registry):
    """A box around the front of Baxter: the elbow and wrist must stay inside too."""
    t = Transfer(store=home, dictionary_params=LEARN)
    demo = t.load()
    box = Cell.parse(["x<=0.88", "z>=0.0", "z<=0.6"])
    result = t.run(demo, "baxter", tmp_path / "box.csv", cell=box, fit_workspace=True)
    baxter = registry.platform("baxter")
    q = registry.controller(baxter).read(tmp_path / "box.csv").positions
    names, frames = checked_points(baxter)
    points = baxter.fk_all(dense_joint_path(q, 0.001)[0])[:, frames][..., :3, 3]
    assert points[..., 0].max() <= 0.88 and points[..., 2].min() >= 0.0
    assert points[..., 2].max() <= 0.6
    assert result.report["cell"]["outside"] == 0


def test_a_boxing_clip_is_fitted_above_the_hp3jc_base_plane(home, tmp_path, shared_data):
    """CMU 13_17 registered onto the HP3JC reaches 0.38 m below its base plane; fitted into
    z >= 0 it becomes a split job (main + parts) that stx verify --cell passes."""
    cmu = shared_data / "cmu"
    env = {"STX_HOME": str(home)}
    args = ["transfer", cmu / "13_17.amc", "--asf", cmu / "13.asf", "--to", "motoman",
            "--orientation", "free", "--trajectories", "1000", "--cell", "z>=0"]
    fitted = run(*args, "--fit-workspace", "--json", "-o", tmp_path / "BOX.JBI", env=env)
    assert fitted.exit_code == 0, fitted.stderr
    report = json.loads(fitted.stdout)
    assert report["fit_workspace"]["scale_factor"] < 1.0 and len(report["outputs"]) > 1
    assert report["cell"]["outside"] == 0
    refused = run(*args, "-o", tmp_path / "REFUSED.JBI", env=env)  # the store is warm now
    assert_one_line_error(refused, 1, "of 4840 frames take motoman's arm out of the cell")
    assert not (tmp_path / "REFUSED.JBI").exists()
    verified = run("verify", tmp_path / "BOX.JBI", "--to", "motoman", "--cell", "z>=0", "--json")
    assert verified.exit_code == 0, verified.stdout
    assert json.loads(verified.stdout)["cell"]["outside"] == 0
    # the parts' joint moves, sampled at 1 mrad: every moving point stays above the plane
    motoman = load_registry().platform("motoman")
    q = load_registry().controller(motoman).read(tmp_path / "BOX.JBI").positions
    assert motoman.fk_all(dense_joint_path(q, 0.001)[0])[:, 2:, 2, 3].min() >= 0.0


def test_a_program_read_back_outside_the_cell_is_removed(motoman, tmp_path):
    """For controllers that do not check the cell as they write (no ``checks_cell``), the
    transfer checks the program read back and removes every file of it if it left."""
    from stx.plugins.transfer import _written_in_cell

    files = [tmp_path / "MAIN.JBI", tmp_path / "MAIN_1.JBI"]
    for f in files:
        f.write_text("/JOB\n")
    q = np.zeros((2, 6))
    q[:, 0] = [-1.0, 1.0]  # the tool swings out to x = 0.405 between points at x = 0.219
    with pytest.raises(LimitError, match="program point 0 or the move after it"):
        _written_in_cell(motoman, q, Cell.parse(["x<=0.35"]), files)
    assert not any(f.exists() for f in files)
    kept = tmp_path / "KEPT.JBI"
    kept.write_text("/JOB\n")
    assert _written_in_cell(motoman, q, Cell.parse(["x<=0.41"]), [kept]).ok and kept.exists()


def test_on_the_hp3jc_a_cell_that_does_not_bind_leaves_its_own_fit_alone(home, tmp_path,
                                                                           shared_data):
    """MSR Action3D a09 (tool held fixed) needs the HP3JC's distance-field fit (scale 0.589;
    the IK search alone gets 0.362): with a cell it never reaches the fit is the same, and
    the report, relative to the registration, is the similarity the job was made with."""
    from stx.core.fitting import adjusted

    t = Transfer(store=home, dictionary_params=LEARN)
    clip = t.load(shared_data / "kinect" / "msr_action3d" / "a09_s01_e01_skeleton3D.txt")
    plain = t.run(clip, "motoman", tmp_path / "A.JBI", fit_workspace=True)
    loose = t.run(clip, "motoman", tmp_path / "B.JBI", fit_workspace=True,
                  cell=Cell.parse(["z>=-10"]))
    assert loose.report["fit_workspace"]["scale_factor"] == pytest.approx(
        plain.report["fit_workspace"]["scale_factor"], abs=1e-12)
    assert loose.transform.allclose(plain.transform)
    floor = t.run(clip, "motoman", tmp_path / "C.JBI", fit_workspace=True,
                  cell=Cell.parse(["z>=0"]))
    fit = floor.report["fit_workspace"]
    assert fit["before"]["unreachable"] == plain.report["fit_workspace"]["before"]["unreachable"]
    registration, _ = t.chain(t.source_platform(clip), floor.platform)
    redone = adjusted(registration, fit["scale_factor"], fit["centroid"], fit["shift"])
    assert redone.allclose(floor.transform)
    assert floor.report["cell"]["outside"] == 0 and fit["scale_factor"] < 0.589


def test_verify_names_each_position_whose_move_leaves_the_cell(motoman):
    from stx.core.trajectory import JointTrajectory
    from stx.core.verification import verify_trajectory

    # S: -1 -> 1 -> 1 -> -1 rad; the tool at x = 0.405 cos(S) passes x = 0.405 m in the
    # first and the last move (55 mm beyond x <= 0.35 m) and rests at 0.219 m in between
    q = np.zeros((4, 6))
    q[:, 0] = [-1.0, 1.0, 1.0, -1.0]
    trajectory = JointTrajectory(np.array([0.0, 4.0, 5.0, 9.0]), q, motoman.joint_names)
    report = verify_trajectory(motoman, trajectory, cell=Cell.parse(["x<=0.35"]))
    assert [(v["sample"], v["kind"], v["joint"]) for v in report.violations] == [
        (0, "cell", "tool"), (2, "cell", "tool")]
    assert [v["value"] for v in report.violations] == pytest.approx([0.055, 0.055], abs=1e-12)
    assert report.cell.worst_distance == pytest.approx(0.055, abs=1e-12) and not report.ok
    assert verify_trajectory(motoman, trajectory, cell=Cell.parse(["x<=0.41"])).ok
    assert "cell" not in verify_trajectory(motoman, trajectory).to_dict()



def test_a_path_pushed_onto_the_side_is_not_left_on_it_by_rounding(home, tmp_path):
    """The direct transfer of the demonstration: its lowest frame lies between the fit's
    subsample, so only the push all the way (not the bisection's least push) serves the whole
    path; moved exactly onto the side it was out by rounding, and the fit went sideways
    (-31.1, 8.2, 17.0) mm towards the workspace centre instead."""
    t = Transfer(store=home, dictionary_params=LEARN)
    demo = t.load()
    plain = t.run(demo, "motoman", tmp_path / "A.JBI", direct=True)
    lowest = plain.target_path.positions[:, 2].min()
    result = t.run(demo, "motoman", tmp_path / "B.JBI", direct=True, cell=Cell.parse(["z>=0"]),
                   fit_workspace=True)
    fit = result.report["fit_workspace"]
    assert fit["scale_factor"] == 1.0
    np.testing.assert_allclose(fit["shift"], [0.0, 0.0, 0.002 - lowest], atol=2e-6)
