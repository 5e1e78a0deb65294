"""The INFORM reader refuses what an NX100 would refuse, naming the file and the line.

The jobs edited here are stx's own output (the golden files in tests/data/inform).
"""

import shutil
from pathlib import Path

import numpy as np
import pytest

from stx.adapters.motoman import MotomanHP3JC
from stx.adapters.motoman.inform_reader import read_program
from stx.core import InputError

GOLDEN = Path(__file__).parent / "data" / "inform"
ROBOT = MotomanHP3JC()


def job_lines(name="XFER01"):
    return (GOLDEN / f"{name}.JBI").read_bytes().decode("ascii").split("\r\n")


def save(folder, name, lines):
    path = folder / name
    path.write_bytes("\r\n".join(lines).encode("ascii"))
    return path


def replace(old, new):
    return lambda lines: [new if line == old else line for line in lines]


def insert_after(anchor, *new):
    return lambda lines: [x for line in lines
                          for x in ((line, *new) if line == anchor else (line,))]


MOVE = "MOVJ C00001 VJ=11.12 PL=3"          # line 17 of XFER01.JBI


def move(options):
    return replace(MOVE, f"MOVJ C00001 {options}")


BAD = [
    ("PL nan", move("VJ=11.12 PL=nan"), 17, "PL=nan is not an integer in 0..8"),
    ("PL 9", move("VJ=11.12 PL=9"), 17, "PL=9 is not an integer in 0..8"),
    ("PL long", move("VJ=11.12 PL=3111"), 17, "PL=3111 is not"),
    ("POSTYPE", replace("///POSTYPE PULSE", "///POSTYPE BOGUS"), 6,
     "///POSTYPE BOGUS: not one of"),
    ("tokens after a move", replace(MOVE, MOVE + " MOVJ C00099 VJ=99 GARBAGE"), 17,
     "MOVJ: unexpected 'MOVJ'"),
    ("garbage line", insert_after("NOP", "%% garbage !! 12 x y"), 16,
     "not an INFORM instruction: '%% garbage !! 12 x y'"),
    ("point line in INST", insert_after("NOP", "C00200=1,2,3,4,5,6"), 16,
     "does not belong in the instruction block"),
    ("TIMER huge", insert_after(MOVE, "TIMER T=1e308"), 18, r"T=1e308 is not in 0.01..655.35"),
    ("TIMER zero", insert_after(MOVE, "TIMER T=0.00"), 18, r"T=0.00 is not in 0.01..655.35"),
    ("TIMER long", insert_after(MOVE, "TIMER T=655.36"), 18, r"T=655.36 is not in"),
    ("VJ huge", move("VJ=1e308 PL=3"), 17, r": VJ=1e308 is not in 0\.01\.\.100$"),
    ("VJ 150", move("VJ=150.00 PL=3"), 17, r": VJ=150\.00 is not in 0\.01\.\.100$"),
    ("VJ exponent", move("VJ=1e1 PL=3"), 17, "write a decimal number"),
    ("first move VJ", replace("MOVJ C00000 VJ=10.00 PL=0", "MOVJ C00000 VJ=0 PL=0"), 16,
     r"VJ=0 is not in 0.01..100"),
    ("MOVC", replace(MOVE, "MOVC C00001 V=50.0"), 17, "MOVC is not supported"),
    ("IMOV", insert_after(MOVE, "IMOV P000 V=50.0"), 18, "IMOV is not supported"),
    ("coordinated", replace(MOVE, MOVE + " +MOVJ EC00000 VJ=10.00"), 17,
     r"coordinated motion \(\+MOVJ"),
    ("JUMP", insert_after(MOVE, "JUMP *L1"), 18, "JUMP is not supported"),
    ("unknown keyword", insert_after(MOVE, "FROBNICATE 3"), 18, "unknown instruction FROBNICATE"),
    ("bad DOUT", insert_after(MOVE, "DOUT OT#(1) !!"), 18, "DOUT: unexpected '!!'"),
    ("name 9 chars", replace("//NAME XFER01", "//NAME ABCDEFGHI"), 2,
     "job name 'ABCDEFGHI' is not valid"),
    ("name lower", replace("//NAME XFER01", "//NAME xfer01"), 2, "job name 'xfer01' is not valid"),
    ("CALL name", insert_after(MOVE, "CALL JOB:xfer02"), 18,
     "CALL JOB:xfer02: job name 'xfer02' is not valid"),
    ("POS attribute", insert_after("///TOOL 0", "///BOGUS 1"), 6,
     "///BOGUS is not a position-block"),
    ("INST attribute", insert_after("///ATTR SC,RW", "///WHATEVER 1"), 14, "///WHATEVER is not an"),
    ("second group", replace("///GROUP1 RB1", "///GROUP1 RB1,BS1"), 14, "single-robot jobs"),
    ("after END", lambda lines: lines[:-1] + ["MOVJ C00000 VJ=10.00", ""], 20,
     "unexpected line after END"),
]


@pytest.mark.parametrize("case", BAD, ids=[c[0] for c in BAD])
def test_a_job_the_nx100_would_refuse_is_an_error_at_its_line(tmp_path, case):
    _, edit, line, message = case
    path = save(tmp_path, "XFER01.JBI", edit(job_lines()))
    if "ABCDEFGHI" in path.read_text():
        path = path.rename(tmp_path / "ABCDEFGHI.JBI")
    with pytest.raises(InputError, match=message) as err:
        read_program(path, ROBOT)
    assert (err.value.source, err.value.line) == (str(path), line)


def test_a_timer_before_the_first_move_holds_it_and_other_instructions_are_kept(tmp_path):
    """TIMER waits T seconds standing still, even before the first move; well-formed
    instructions that do not move the arm are accepted, kept verbatim, and add no time."""
    plain = read_program(GOLDEN / "XFER01.JBI", ROBOT).trajectory
    extra = ["DOUT OT#(3) ON", "WAIT IN#(1)=ON T=5.00", "'a comment", 'MSG "PART DONE"',
             "SET B000 1"]
    lines = insert_after(MOVE, *extra)(insert_after("NOP", "TIMER T=5.00")(job_lines()))
    program = read_program(save(tmp_path, "XFER01.JBI", lines), ROBOT)
    held = program.trajectory
    assert held.duration == pytest.approx(plain.duration + 5.0, abs=1e-12)
    np.testing.assert_allclose(held.t[:2], [0.0, 5.0])
    np.testing.assert_array_equal(held.positions[1], held.positions[0])   # standing still
    np.testing.assert_array_equal(held.positions[1:], plain.positions)
    assert program.sources[1] == ("XFER01", 16)                           # the TIMER's line
    assert program.kept == [e for e in extra if not e.startswith("'")]


def test_bytes_that_are_not_ascii_text(tmp_path):
    data = (GOLDEN / "XFER01.JBI").read_bytes()
    nul = tmp_path / "nul" / "XFER01.JBI"
    nul.parent.mkdir()
    nul.write_bytes(data + b"\0" * 40)
    with pytest.raises(InputError, match="NUL bytes") as err:
        read_program(nul, ROBOT)
    assert err.value.line == 20
    bom = tmp_path / "XFER01.JBI"
    bom.write_bytes(b"\xef\xbb\xbf" + data)
    with pytest.raises(InputError, match="starts with a UTF-8 byte-order mark; INFORM jobs "
                                         "are ASCII") as err:
        read_program(bom, ROBOT)
    assert err.value.line == 1


@pytest.fixture
def split_job(tmp_path):
    """stx's split golden job: SPLIT.JBI calls SPLIT_1, SPLIT_2, SPLIT_3 (lines 10-12)."""
    for path in GOLDEN.glob("SPLIT*.JBI"):
        shutil.copy(path, tmp_path)
    return tmp_path


def test_a_call_cycle_is_reported_at_the_call_that_closes_it(split_job):
    part = split_job / "SPLIT_3.JBI"
    lines = job_lines("SPLIT_3")
    k = lines.index("END")
    save(split_job, "SPLIT_3.JBI", lines[:k] + ["CALL JOB:SPLIT"] + lines[k:])
    with pytest.raises(InputError, match="CALL JOB:SPLIT closes a CALL cycle: "
                                         "SPLIT -> SPLIT_3 -> SPLIT") as err:
        read_program(split_job / "SPLIT.JBI", ROBOT)
    assert (err.value.source, err.value.line) == (str(part), k + 1)


def test_a_bad_call_is_reported_at_the_call(split_job):
    main = save(split_job, "SPLIT.JBI", replace("CALL JOB:SPLIT_2", "CALL JOB:split_2")(
        job_lines("SPLIT")))
    with pytest.raises(InputError, match="job name 'split_2' is not valid") as err:
        read_program(main, ROBOT)
    assert (err.value.source, err.value.line) == (str(main), 11)


def test_a_called_job_with_another_name_is_reported_at_its_name_line(split_job):
    part = save(split_job, "SPLIT_2.JBI", replace("//NAME SPLIT_2", "//NAME SPLIT_9")(
        job_lines("SPLIT_2")))
    with pytest.raises(InputError, match=r"//NAME SPLIT_9 does not match the file name "
                                         r"SPLIT_2.JBI \(called by CALL JOB:SPLIT_2 at "
                                         r"SPLIT.JBI:11\)") as err:
        read_program(split_job / "SPLIT.JBI", ROBOT)
    assert (err.value.source, err.value.line) == (str(part), 2)
