"""INFORM reader, `stx verify` of jobs, and jobs as a source (issue 6, requirement 6)."""

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from stx.adapters.motoman import MotomanHP3JC
from stx.adapters.motoman.controller import InformReader, MotomanController
from stx.adapters.motoman.inform_reader import parse_jobs, read_program
from stx.cli.main import main
from stx.core import InputError, JointTrajectory
from stx.plugins.registry import load_registry

ROBOT = MotomanHP3JC()
PPD = np.array([1137.77, 2546.73, 1313.19, 1365.28, 1137.97, 926.72])
VMAX = np.array([210, 180, 225, 375, 375, 500.0])        # deg/s

# shared/reference/inform-jbi.md section 6, with an I/O line and comments added
EXAMPLE = """/JOB
//NAME XFER01
//POS
///NPOS 3,0,0,0,0,0
///TOOL 0
///POSTYPE PULSE
///PULSE
C00000=0,0,0,0,0,0
C00001=11378,-25467,13132,0,-11380,0
C00002=22755,-12734,6566,13653,-22759,9267
//INST
///DATE 2024/01/15 10:30
///COMM SKILL TRANSFER DEMO
///ATTR SC,RW
///GROUP1 RB1
NOP
'move to the start
MOVJ C00000 VJ=10.00
MOVJ C00001 VJ=25.00 PL=3
DOUT OT#(3) ON
TIMER T=0.50
MOVL C00002 V=50.0 PL=0
MOVJ C00000 VJ=10.00
END
"""


def write(folder, name, text, newline="\r\n"):
    path = folder / name
    path.write_bytes(text.replace("\n", newline).encode("ascii"))
    return path


def test_reference_example_by_hand(tmp_path):
    program = read_program(write(tmp_path, "XFER01.JBI", EXAMPLE), ROBOT)
    traj = program.trajectory
    pulses = np.array([[0] * 6, [11378, -25467, 13132, 0, -11380, 0],
                       [22755, -12734, 6566, 13653, -22759, 9267]])
    deg = pulses / PPD
    np.testing.assert_allclose(np.degrees(traj.positions[:2]), deg[:2], atol=1e-12)
    np.testing.assert_allclose(np.degrees(traj.positions[1]), [10, -10, 10, 0, -10, 0], atol=1e-3)
    # MOVJ at VJ=25: the slowest axis at a quarter of its speed
    t1 = (np.abs(deg[1]) / VMAX).max() / 0.25
    # TIMER T=0.50 holds C00001; MOVL at 50 mm/s along the tool chord
    fk = ROBOT.tool_positions(np.radians(deg))
    t3 = t1 + 0.5 + np.linalg.norm(fk[2] - fk[1]) / 0.05
    t4 = t3 + (np.abs(deg[2]) / VMAX).max() / 0.10
    np.testing.assert_allclose(traj.t, [0, t1, t1 + 0.5, t3, t4], rtol=1e-12)
    np.testing.assert_array_equal(traj.positions[2], traj.positions[1])
    assert program.kept == ["DOUT OT#(3) ON"]
    assert program.sources[1] == ("XFER01", 19)
    assert program.jobs == ["XFER01"]


@pytest.mark.parametrize("newline", ["\n", "\r", "\r\n"])
def test_any_line_ending(tmp_path, newline):
    traj = read_program(write(tmp_path, "XFER01.JBI", EXAMPLE, newline), ROBOT).trajectory
    assert len(traj) == 5


BAD = [
    ("no /JOB", lambda s: s.replace("/JOB\n", "", 1), 1, "starts with /JOB"),
    ("NPOS", lambda s: s.replace("///NPOS 3", "///NPOS 4"), 4, "declares 4,0,0,0,0,0"),
    ("pulse", lambda s: s.replace("-25467", "-25x67"), 9, "must be integers"),
    ("axes", lambda s: s.replace("C00000=0,0,0,0,0,0", "C00000=0,0,0,0,0"), 8, "has 5 axes"),
    ("RECTAN", lambda s: s.replace("///PULSE", "///RECTAN"), 8, "not a PULSE point"),
    ("NOP", lambda s: s.replace("NOP\n", ""), 17, "first instruction must be NOP"),
    ("END", lambda s: s.replace("END\n", ""), 23, "does not end with END"),
    ("point", lambda s: s.replace("MOVJ C00001", "MOVJ C00007"), 19, "does not define"),
    ("VJ", lambda s: s.replace("VJ=25.00", "VJ=fast"), 19, "MOVJ VJ is missing or not a number"),
    ("name", lambda s: s.replace("//NAME XFER01", "//NAME OTHER"), 2, "does not match the file"),
    ("variable", lambda s: s.replace("MOVJ C00001", "MOVJ P001"), 19, "needs a C point"),
]


@pytest.mark.parametrize("case", BAD, ids=[c[0] for c in BAD])
def test_bad_jobs_name_file_and_line(tmp_path, case):
    _, edit, line, message = case
    path = write(tmp_path, "XFER01.JBI", edit(EXAMPLE))
    with pytest.raises(InputError, match=message) as err:
        read_program(path, ROBOT)
    assert err.value.source == str(path) and err.value.line == line


def test_non_ascii_is_refused(tmp_path):
    path = tmp_path / "XFER01.JBI"
    path.write_bytes(EXAMPLE.replace("SKILL", "SK\u00cfLL").encode("latin-1"))
    with pytest.raises(InputError, match="not ASCII") as err:
        read_program(path, ROBOT)
    assert err.value.line == 13


def small_job(name, points, extra=""):
    lines = ["/JOB", f"//NAME {name}", "//POS", f"///NPOS {len(points)},0,0,0,0,0",
             "///TOOL 0", "///POSTYPE PULSE", "///PULSE"]
    lines += [f"C{i:05d}=" + ",".join(map(str, p)) for i, p in enumerate(points)]
    lines += ["//INST", "///DATE 2024/01/15 10:30", "///ATTR SC,RW", "///GROUP1 RB1", "NOP"]
    lines += [f"MOVJ C{i:05d} VJ=50.00" for i in range(len(points))]
    return "\n".join(lines + ([extra] if extra else []) + ["END"]) + "\n"


def test_calls_are_followed_in_the_same_folder(tmp_path):
    write(tmp_path, "PART_A.JBI", small_job("PART_A", [[0] * 6, [1138, 0, 0, 0, 0, 0]]))
    write(tmp_path, "part_b.jbi", small_job("PART_B", [[1138, 0, 0, 0, 0, 0], [2276, 0, 0, 0, 0, 0]]))
    main_job = small_job("MAIN", []).replace("NOP\n", "NOP\nCALL JOB:PART_A\nCALL JOB:PART_B\n")
    program = read_program(write(tmp_path, "MAIN.JBI", main_job), ROBOT)
    assert program.jobs == ["MAIN", "PART_A", "PART_B"]
    # the repeated point at the call boundary adds no sample
    np.testing.assert_array_equal(ROBOT.angles_to_pulses(program.trajectory.positions)[:, 0],
                                  [0, 1138, 2276])
    dt = 1138 / 1137.77 / 210 / 0.5
    np.testing.assert_allclose(program.trajectory.t, [0, dt, 2 * dt])


def test_missing_and_cyclic_calls(tmp_path):
    missing = small_job("MAIN", [[0] * 6]).replace("NOP\n", "NOP\nCALL JOB:NOWHERE\n")
    path = write(tmp_path, "MAIN.JBI", missing)
    with pytest.raises(InputError, match="no NOWHERE.JBI") as err:
        read_program(path, ROBOT)
    assert err.value.line == 14
    write(tmp_path, "LOOP.JBI", small_job("LOOP", [[0] * 6], "CALL JOB:LOOP"))
    with pytest.raises(InputError, match="CALL cycle"):
        read_program(tmp_path / "LOOP.JBI", ROBOT)


def test_a_file_may_hold_several_jobs(tmp_path):
    text = small_job("DUMP", [[0] * 6], "CALL JOB:SECOND") + small_job("SECOND", [[0, 2547, 0, 0, 0, 0]])
    path = write(tmp_path, "DUMP.JBI", text)
    assert [j.name for j in parse_jobs(path)] == ["DUMP", "SECOND"]
    assert read_program(path, ROBOT).jobs == ["DUMP", "SECOND"]


def test_write_read_round_trip_through_the_controller(tmp_path):
    controller = MotomanController(ROBOT)
    t = np.linspace(0, 4, 401)
    q = np.column_stack([0.5 * np.sin(t), 0.3 * np.sin(0.5 * t), 0.2 * t, np.zeros_like(t),
                         -0.5 + 0.1 * t, np.cos(t)])
    files = controller.write(JointTrajectory(t, q, ROBOT.joint_names), tmp_path / "RT.JBI")
    back = controller.read(files[0])
    assert back.joint_names == ROBOT.joint_names
    assert abs(back.duration - 4.0) < 0.01
    # every read-back position is on the original path (within the thinning tolerance)
    interp = np.column_stack([np.interp(back.t, t, q[:, j]) for j in range(6)])
    assert np.abs(back.positions - interp).max() < np.radians(0.1)


def verify(*args):
    return CliRunner().invoke(main, ["verify", *map(str, args)])


def test_stx_verify_reports_margins_and_speed_violations(tmp_path):
    good = write(tmp_path, "XFER01.JBI", EXAMPLE)
    result = verify(good, "--to", "motoman", "--json")
    assert result.exit_code == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["ok"] and data["frames"] == 5 and data["platform"] == "motoman"
    assert 0.25 - 1e-9 <= data["margins"]["l"]["velocity_fraction"] < 1     # VJ=25 on L
    assert data["margins"]["s"]["position"] == pytest.approx(np.radians(165 - 22755 / 1137.77))
    np.testing.assert_allclose(data["tool_path"]["start"], [0.405, 0, 0.447], atol=1e-9)
    # a hand-edited job with L beyond its limit and a MOVL far too fast for the joints
    fast = EXAMPLE.replace("V=50.0", "V=9000.0").replace("-25467", "-127336")
    (tmp_path / "edited").mkdir()
    result = verify(write(tmp_path / "edited", "XFER01.JBI", fast), "--to", "motoman", "--json")
    assert result.exit_code == 1
    data = json.loads(result.stdout)
    kinds = {(v["kind"], v["joint"]) for v in data["violations"]}
    assert ("position", "l") in kinds and "velocity" in {kind for kind, _ in kinds}
    # VJ above 100 % is not a job the NX100 runs: a reader error naming the line
    edited = write(tmp_path / "edited", "XFER01.JBI", EXAMPLE.replace("VJ=25.00", "VJ=150.00"))
    result = verify(edited, "--to", "motoman")
    assert result.exit_code == 2
    assert result.stderr.strip() == f"Error: {edited}:19: VJ=150.00 is not in 0.01..100"


def test_a_violation_names_the_part_job_and_line_it_comes_from(tmp_path):
    """In a split job the sample numbers run over all parts; each violation also says
    which file and line made that sample (the MOVJ to the bad point)."""
    import shutil

    golden = Path(__file__).parent / "data" / "inform"
    for name in ("SPLIT", "SPLIT_1", "SPLIT_2", "SPLIT_3"):
        shutil.copy(golden / f"{name}.JBI", tmp_path / f"{name}.JBI")
    part = tmp_path / "SPLIT_2.JBI"
    part.write_bytes(part.read_bytes().replace(b"C00001=17067,", b"C00001=999999,"))
    result = verify(tmp_path / "SPLIT.JBI", "--to", "motoman", "--json")
    assert result.exit_code == 1
    (violation,) = json.loads(result.stdout)["violations"][:1]
    assert (violation["kind"], violation["joint"]) == ("position", "s")
    assert violation["where"] == "SPLIT_2.JBI:17"           # MOVJ C00001 VJ=9.53 PL=3
    text = verify(tmp_path / "SPLIT.JBI", "--to", "motoman")
    assert f"sample {violation['sample']} (SPLIT_2.JBI:17) joint s position" in text.stderr


def test_stx_verify_bad_job_is_one_line_exit_2(tmp_path):
    path = write(tmp_path, "XFER01.JBI", EXAMPLE.replace("NOP\n", ""))
    result = verify(path, "--to", "motoman")
    assert result.exit_code == 2
    assert result.stderr.strip() == (f"Error: {path}:17: the first instruction must be NOP, "
                                     "got 'MOVJ C00000 VJ=10.00'")


def test_a_job_is_a_source_recording(tmp_path):
    path = write(tmp_path, "XFER01.JBI", EXAMPLE)
    registry = load_registry(autoload=False)
    assert InformReader in registry.readers()          # through the stx_readers hook
    reader = registry.reader_for(path)
    assert isinstance(reader, InformReader)
    assert isinstance(registry.controller("motoman"), MotomanController)   # stx_controllers
    recording = reader.read(path)
    assert recording.platform == "motoman" and recording.path.frame == "motoman"
    np.testing.assert_allclose(recording.path.positions,
                               ROBOT.tool_positions(recording.joints.positions), atol=1e-12)
    assert recording.path.orientations.shape == (5, 3, 3)
    assert recording.notes["format"] == "inform" and recording.notes["jobs"] == ["XFER01"]
    # claimed by content, whatever the name
    other = write(tmp_path, "program.txt", EXAMPLE)
    assert isinstance(registry.reader_for(other, platform_name="motoman"), InformReader)
    assert not InformReader().claims(other, b"t,a,b\n")
