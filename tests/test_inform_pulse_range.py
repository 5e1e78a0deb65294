"""A pulse an NX100 position cannot hold (beyond signed 32 bits) is refused at its C line;
a pulse inside that range but beyond a joint limit is a verifier violation, as before."""

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from stx.adapters.motoman import MotomanHP3JC
from stx.adapters.motoman.inform_reader import read_program
from stx.cli.main import main
from stx.core import InputError

GOLDEN = Path(__file__).parent / "data" / "inform"
POINT = "C00001=11378,-25467,13132,0,-11380,0"        # line 9 of XFER01.JBI


def job_with_point(folder, point):
    """XFER01.JBI (stx's golden job) with its C00001 line replaced by ``point``."""
    text = (GOLDEN / "XFER01.JBI").read_bytes().decode("ascii")
    assert POINT in text
    path = folder / "XFER01.JBI"
    path.write_bytes(text.replace(POINT, point).encode("ascii"))
    return path


@pytest.mark.parametrize("pulse, axis", [("99999999999999999999999", "2 (L)"),
                                         (str(2**31), "2 (L)"),
                                         (str(-2**31 - 1), "2 (L)")])
def test_a_pulse_beyond_32_bits_is_refused_at_its_point_line(tmp_path, pulse, axis):
    path = job_with_point(tmp_path, f"C00001=11378,{pulse},13132,0,-11380,0")
    with pytest.raises(InputError) as err:
        read_program(path, MotomanHP3JC())
    assert (err.value.source, err.value.line) == (str(path), 9)
    assert err.value.reason == (f"point C00001: pulse {pulse} of axis {axis} is beyond the "
                                "32-bit range of an NX100 position")


def test_the_last_axis_is_named_too(tmp_path):
    path = job_with_point(tmp_path, "C00001=11378,-25467,13132,0,-11380,-4294967296")
    with pytest.raises(InputError, match=r"pulse -4294967296 of axis 6 \(T\) is beyond"):
        read_program(path, MotomanHP3JC())


def test_the_32_bit_extremes_are_read(tmp_path):
    path = job_with_point(tmp_path, f"C00001={2**31 - 1},{-2**31},13132,0,-11380,0")
    program = read_program(path, MotomanHP3JC())
    assert len(program.trajectory.t) == 3


def test_stx_verify_huge_pulse_is_one_line_at_the_point_and_big_pulse_a_violation(tmp_path):
    huge = job_with_point(tmp_path, "C00001=11378,99999999999999999999999,13132,0,-11380,0")
    result = CliRunner().invoke(main, ["verify", str(huge), "--to", "motoman"])
    assert result.exit_code == 2
    assert result.stderr.strip() == (f"Error: {huge}:9: point C00001: pulse "
                                     "99999999999999999999999 of axis 2 (L) is beyond the "
                                     "32-bit range of an NX100 position")
    big = job_with_point(tmp_path, "C00001=11378,9999999,13132,0,-11380,0")
    result = CliRunner().invoke(main, ["verify", str(big), "--to", "motoman", "--json"])
    assert result.exit_code == 1, result.stderr
    violations = json.loads(result.stdout)["violations"]
    assert {(v["kind"], v["joint"]) for v in violations} == {("position", "l")}
