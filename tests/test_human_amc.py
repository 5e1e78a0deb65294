"""AMC parsing (issue 3, req. 1 and 7): frames by bone name, units, and bad input by line."""

import math

import numpy as np
import pytest

from stx.adapters.human import amc
from stx.adapters.human.amc import parse_amc, parse_amc_text
from stx.adapters.human.asf import parse_asf
from stx.core import InputError

# frame counts from shared/data/README.md section 1
FRAMES = {"13_17": 4840, "14_10": 4239, "13_29": 4592, "14_20": 4644, "07_05": 517, "124_01": 643}


@pytest.fixture(scope="module")
def asf13(shared_data):
    return parse_asf(shared_data / "cmu" / "13.asf")


@pytest.fixture(scope="module")
def text1317(shared_data):
    return (shared_data / "cmu" / "13_17.amc").read_bytes().decode()


@pytest.fixture(scope="module")
def small(text1317):
    """The header and first three frames of 13_17 (CRLF, as in the file)."""
    lines = text1317.split("\n")
    return "\n".join(lines[: 3 + 3 * 30]) + "\n"


@pytest.mark.parametrize("clip", sorted(FRAMES))
def test_frame_counts(shared_data, clip):
    subject = clip.split("_")[0]
    skeleton = parse_asf(shared_data / "cmu" / f"{subject}.asf")
    motion = parse_amc(shared_data / "cmu" / f"{clip}.amc", skeleton)
    assert motion.frames == FRAMES[clip] and motion.first_frame == 1
    assert motion.values["rhumerus"].shape == (FRAMES[clip], 3)


def test_values_are_si_and_in_dof_order(shared_data, asf13):
    motion = parse_amc(shared_data / "cmu" / "13_17.amc", asf13)
    # frame 1 of 13_17: "root 4.10189 17.5181 -3.86645 -4.24567 -41.4403 7.2842"
    np.testing.assert_allclose(motion.values["root"][0, :3],
                               np.array([4.10189, 17.5181, -3.86645]) * 0.0254 / 0.45)
    np.testing.assert_allclose(np.degrees(motion.values["root"][0, 3:]), [-4.24567, -41.4403, 7.2842])
    np.testing.assert_allclose(np.degrees(motion.values["rhumerus"][0]), [-28.1507, 26.8302, -84.9592])
    assert motion.dofs["rclavicle"] == ("ry", "rz")
    assert motion.frame_line("rhumerus", 0) == 13 and motion.degrees
    assert "rory3" in motion.asf_hint


def test_fast_and_line_by_line_parsers_agree(text1317, asf13):
    lines = text1317.split("\n")
    start, _, fully, _ = amc._header(lines, "x", True)
    dofs = {"root": asf13.root_order, **{n: b.dofs for n, b in asf13.bones.items() if b.dofs}}
    fast = amc._parse_regular(lines, start, dofs)
    slow = amc._parse_general(lines, start, dofs, fully, asf13, "x")
    assert fast is not None and fast[:2] == slow[:2] == (1, 4840)
    for name in dofs:
        np.testing.assert_array_equal(fast[2][name], slow[2][name])
        np.testing.assert_array_equal(fast[3][name], slow[3][name])


def test_bones_are_parsed_by_name_in_any_order(small, asf13):
    lines = small.split("\n")
    frames = [lines[3 + 30 * k: 3 + 30 * (k + 1)] for k in range(3)]
    shuffled = lines[:3]
    for k, frame in enumerate(frames):
        body = frame[1:]
        shuffled += [frame[0]] + (body[::-1] if k % 2 == 0 else body[5:] + body[:5])
    a = parse_amc_text(small, asf13)
    b = parse_amc_text("\n".join(shuffled) + "\n", asf13)
    for name in a.values:
        np.testing.assert_array_equal(a.values[name], b.values[name])


def test_lf_comments_and_radians(small, asf13):
    a = parse_amc_text(small, asf13)
    lf = small.replace("\r\n", "\n").replace(":DEGREES", "# a comment\n:DEGREES")
    b = parse_amc_text(lf, asf13)
    np.testing.assert_array_equal(a.values["rradius"], b.values["rradius"])
    rad = small.replace(":DEGREES", ":RADIANS")
    c = parse_amc_text(rad, asf13)
    np.testing.assert_allclose(c.values["rradius"], np.degrees(a.values["rradius"]))
    # translations stay length units times metres per unit whatever the angle unit
    np.testing.assert_allclose(c.values["root"][:, :3], a.values["root"][:, :3])


def test_partially_specified_frames_hold_the_last_value(small, asf13):
    text = small.replace(":FULLY-SPECIFIED\r\n", "")
    lines = text.split("\n")
    second = lines.index("2\r")
    dropped = [line for k, line in enumerate(lines) if not (k > second and line.startswith("rradius")
                                                            and k < second + 30)]
    motion = parse_amc_text("\n".join(dropped), asf13)
    assert motion.values["rradius"][1, 0] == motion.values["rradius"][0, 0]
    assert motion.frame_line("rradius", 1) == 0
    with pytest.raises(InputError, match="lacks bone"):
        parse_amc_text("\n".join(dropped).replace("#!OML", ":FULLY-SPECIFIED\n#!OML"), asf13)


def _line(text, prefix, nth=0):
    return [k for k, line in enumerate(text.split("\n"), 1) if line.startswith(prefix)][nth]


@pytest.mark.parametrize("change, at, reason", [
    (("rradius 99.2521", "rradius 99.2521 3.0"), "rradius 99.2521 3.0",
     r"has 2 values, expected 1 \(its dofs in 13.asf\)"),
    (("rradius 99.2521", "rradius"), "rradius\r", "has 0 values, expected 1"),
    (("rhumerus -28.1507", "rhumerus abc"), "rhumerus abc", "'abc' is not a number"),
    (("rhumerus -28.1507", "rhumerus nan"), "rhumerus nan", "not finite"),
    (("rhumerus -28.1507", "rhumerus inf"), "rhumerus inf", "not finite"),
    # finite, but unwrapping it would swamp every later frame's angle in rounding
    (("rhumerus -28.1507", "rhumerus 1e308"), "rhumerus 1e308", r"beyond \+-1e\+06"),
    (("rradius 99.2521", "rradius -2e6"), "rradius -2e6", r"beyond \+-1e\+06"),
    (("rfingers 7.12502", "rnose 7.12502"), "rnose", "'rnose' is not a moving bone"),
    (("\n2\r\n", "\n2.5\r\n"), "2.5", "'2.5' is neither a frame number"),
    (("\n2\r\n", "\ntwo\r\n"), "two", "'two' is neither a frame number"),
])
def test_bad_lines_are_named(small, asf13, change, at, reason):
    bad = small.replace(*change, 1)
    with pytest.raises(InputError, match=reason) as info:
        parse_amc_text(bad, asf13, "13_17.amc")
    assert info.value.line == _line(bad, at)
    assert str(info.value).startswith(f"13_17.amc:{info.value.line}: ")


def test_bone_without_dofs_in_the_amc_is_refused(small, asf13):
    bad = small.replace("rfingers 7.12502", "lhipjoint 1.0", 1)
    with pytest.raises(InputError, match="'lhipjoint' is not a moving bone") as info:
        parse_amc_text(bad, asf13)
    assert info.value.line == _line(bad, "lhipjoint")


def test_truncated_frame_names_its_frame_line(small, asf13):
    cut = small[: small.rindex("rradius")]  # frame 3 ends early
    with pytest.raises(InputError, match="frame 3 lacks bone") as info:
        parse_amc_text(cut, asf13)
    assert info.value.line == _line(cut, "3\r")
    half_line = small[: small.rindex("rhumerus") + 15]  # a cut value line
    with pytest.raises(InputError, match="has 1 values, expected 3"):
        parse_amc_text(half_line, asf13)


def test_frame_numbers_must_be_consecutive(small, asf13):
    bad = small.replace("\n2\r\n", "\n4\r\n", 1)
    with pytest.raises(InputError, match="frame number 4 follows frame 1") as info:
        parse_amc_text(bad, asf13)
    assert info.value.line == _line(bad, "4\r")
    dup = small.replace("rradius 99.2521\r\n", "rradius 99.2521\r\nrradius 98\r\n", 1)
    with pytest.raises(InputError, match="appears twice in frame 1"):
        parse_amc_text(dup, asf13)


def test_empty_binary_and_header_only_files(tmp_path, asf13, small):
    empty = tmp_path / "e.amc"
    empty.write_bytes(b"")
    with pytest.raises(InputError, match="empty"):
        parse_amc(empty, asf13)
    binary = tmp_path / "b.amc"
    binary.write_bytes(b":FULLY-SPECIFIED\n1\nroot \x00\x01\x02\n")
    with pytest.raises(InputError, match="binary") as info:
        parse_amc(binary, asf13)
    assert info.value.line == 3
    latin = tmp_path / "l.amc"
    latin.write_bytes(b":DEGREES\n1\nroot \xff\n")
    with pytest.raises(InputError, match="not a text file"):
        parse_amc(latin, asf13)
    with pytest.raises(InputError, match="no frames"):
        parse_amc_text(":FULLY-SPECIFIED\n:DEGREES\n", asf13)
    with pytest.raises(InputError, match="before the first frame number"):
        parse_amc_text(":DEGREES\nroot 1 2 3 4 5 6\n", asf13)


def test_angles_beyond_the_asf_limits_are_kept(shared_data, asf13):
    motion = parse_amc(shared_data / "cmu" / "13_17.amc", asf13)
    rz = np.degrees(motion.values["rhumerus"][:, 2])
    assert rz.min() == pytest.approx(-100.2, abs=0.1)  # limit is -90 (data README)
    assert math.isclose(np.degrees(motion.values["rfingers"]).std(), 0.0, abs_tol=1e-9)
