"""Baxter playback CSV: a gripper outside 0..100 % (shared/reference/baxter.md section 4.1,
``Gripper.position()``) is an input error naming the file, the line and the column."""

import pytest

from clihelpers import assert_one_line_error, run
from stx.adapters.baxter import BaxterRightArm
from stx.adapters.baxter.controller import BaxterController
from stx.core import InputError

NEUTRAL = [0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0]
HEADER = ("time,left_s0,left_s1,left_e0,left_e1,left_w0,left_w1,left_w2,left_gripper,"
          "right_s0,right_s1,right_e0,right_e1,right_w0,right_w1,right_w2,right_gripper")


def playback(path, grippers):
    """A still playback CSV, one row per ``(left, right)`` gripper pair, 10 ms apart."""
    arm = ",".join(str(v) for v in NEUTRAL)
    rows = [f"{k * 0.01:.6f},{arm},{left},{arm},{right}" for k, (left, right) in enumerate(grippers)]
    path.write_text(HEADER + "\n" + "\n".join(rows) + "\n")
    return path


@pytest.mark.parametrize("grippers, line, message", [
    ([(100.0, 100.0), (100.0, 100.0), (500, 100.0)], 4, "left_gripper 500 %"),
    ([(100.0, 100.0), (0.0, -5), (0.0, 0.0)], 3, "right_gripper -5 %"),
    ([(100.0, 100.01), (100.0, 100.0)], 2, "right_gripper 100.01 %"),
])
def test_a_gripper_outside_its_range_names_the_line(tmp_path, grippers, line, message):
    f = playback(tmp_path / "grip.csv", grippers)
    with pytest.raises(InputError) as info:
        BaxterController(BaxterRightArm()).read(f)
    assert str(info.value) == f"{f}:{line}: {message} is not within [0, 100] percent " \
                              "(0 closed, 100 open)"
    assert_one_line_error(run("verify", f, "--to", "baxter"), 2, f"{f}:{line}: {message} ")


def test_grippers_at_the_ends_of_the_range_are_read(tmp_path):
    f = playback(tmp_path / "ends.csv", [(0.0, 100.0), (100.0, 0.0)])
    assert len(BaxterController(BaxterRightArm()).read(f)) == 2
    assert run("verify", f, "--to", "baxter").exit_code == 0
