"""ASF parsing (issue 3, req. 1): grammar, units, axes, and errors naming the line."""

import math

import numpy as np
import pytest

from stx.adapters.human.asf import parse_asf, parse_asf_text
from stx.core import InputError

CMU_UNIT = 0.0254 / 0.45  # metres per CMU length unit (shared/reference/cmu-asf-amc.md 4)


@pytest.fixture(scope="module")
def asf13(shared_data):
    return parse_asf(shared_data / "cmu" / "13.asf")


@pytest.fixture(scope="module")
def text13(shared_data):
    return (shared_data / "cmu" / "13.asf").read_bytes().decode()


def test_cmu_skeleton_has_31_nodes_and_metric_lengths(asf13):
    assert len(asf13.bones) == 30 and asf13.name == "VICON"
    assert asf13.metres_per_unit == pytest.approx(0.056444, abs=1e-6)
    assert asf13.bones["rhumerus"].length == pytest.approx(6.1067 * CMU_UNIT)
    assert asf13.bones["rhumerus"].length == pytest.approx(0.345, abs=5e-4)
    assert asf13.root_order == ("tx", "ty", "tz", "rx", "ry", "rz")
    assert asf13.parent["rclavicle"] == "thorax" and asf13.parent["lhipjoint"] == "root"
    assert asf13.chain_to("rhand") == ["lowerback", "upperback", "thorax", "rclavicle",
                                       "rhumerus", "rradius", "rwrist", "rhand"]


def test_dofs_in_written_order_and_limits_in_radians(asf13):
    hum = asf13.bones["rhumerus"]
    assert hum.dofs == ("rx", "ry", "rz")
    np.testing.assert_allclose(np.degrees(hum.limits), [(-90, 60), (-90, 90), (-90, 90)])
    assert asf13.bones["rclavicle"].dofs == ("ry", "rz")
    assert asf13.bones["lhipjoint"].dofs == () and asf13.bones["lhipjoint"].limits == ()


def test_axis_matrix_is_rz_ry_rx(asf13):
    # rhumerus axis 180 30 90 XYZ: C = Rz(90) Ry(30) Rx(180), multiplied out by hand
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    expected = np.array([[0, 1, 0], [c, 0, -s], [-s, 0, -c]])
    np.testing.assert_allclose(asf13.bones["rhumerus"].axis, expected, atol=1e-12)
    # direction is a unit vector in the global rest frame, as written
    np.testing.assert_allclose(asf13.bones["rclavicle"].direction,
                               np.array([-0.9009, 0.425937, -0.0834057]) / 1.0, atol=1e-5)


def _sections(text):
    """The file split at its ':keyword' lines (header first)."""
    parts, current = [], []
    for line in text.splitlines(keepends=True):
        if line.startswith(":") and current:
            parts.append(current)
            current = []
        current.append(line)
    parts.append(current)
    return ["".join(p) for p in parts]


def _same(a, b):
    assert a.bones.keys() == b.bones.keys() and a.parent == b.parent
    for name in a.bones:
        x, y = a.bones[name], b.bones[name]
        np.testing.assert_allclose(x.offset, y.offset, atol=1e-12)
        np.testing.assert_allclose(x.axis, y.axis, atol=1e-12)
        assert x.dofs == y.dofs
        np.testing.assert_allclose(x.limits, y.limits)


def test_sections_in_any_order_lf_and_comments(asf13, text13):
    parts = _sections(text13)
    reordered = "".join(parts[::-1])  # hierarchy first, units after the bones
    _same(asf13, parse_asf_text(reordered))
    lf = text13.replace("\r\n", "\n")
    _same(asf13, parse_asf_text(lf))
    commented = lf.replace("\n  begin\n", "\n  begin # a bone\n# a comment line\n")
    _same(asf13, parse_asf_text(commented))


def test_units_scale_lengths_and_radians_convert_angles(text13, asf13):
    doubled = text13.replace("length 0.45", "length 0.9")
    half = parse_asf_text(doubled)
    assert half.bones["rhumerus"].length == pytest.approx(asf13.bones["rhumerus"].length / 2)
    rad = text13.replace("angle deg", "angle rad").replace("axis 180 30 90", "axis 3.14159265358979 0.523598775598299 1.5707963267949")
    rad = rad.replace("(-90.0 60.0)", "(-1.5707963267949 1.0471975511966)")
    got = parse_asf_text(rad).bones["rhumerus"]
    np.testing.assert_allclose(got.axis, asf13.bones["rhumerus"].axis, atol=1e-9)
    assert got.limits[0] == pytest.approx(asf13.bones["rhumerus"].limits[0])


def _line_of(text, needle, nth=0):
    lines = text.split("\n")
    hits = [k for k, line in enumerate(lines, 1) if needle in line]
    return hits[nth]


@pytest.mark.parametrize("change, needle, reason", [
    (("dof rx ry rz\r\n    limits (-90.0 60.0)", "dof rx ry qz\r\n    limits (-90.0 60.0)"),
     "dof rx ry qz", "dof of 'rhumerus'"),
    (("length 6.1067", "length six"), "length six", "is not a number"),
    (("length 6.1067", "length nan"), "length nan", "NaN"),
    # 1e308 units: the arm's forward kinematics would overflow (11 m: a unit mistake)
    (("length 6.1067", "length 1e308"), "length 1e308", "over 10 m, longer than any human"),
    (("length 6.1067", "length 195"), "length 195", "over 10 m"),
    (("axis 180 30 90   XYZ", "axis 180 1e308 90   XYZ"), "axis 180 1e308", r"angle 1e308 is "
     r"beyond \+-1e\+06"),
    (("direction -1 -4.48953e-011 -1.03572e-027", "direction -1 -4.48953e-011"),
     "direction -1 -4.48953e-011", "needs 3 values"),
    (("rhumerus rradius", "rhumerus rradius rnose"), "rhumerus rradius rnose", "'rnose'"),
    (("axis 180 30 90   XYZ", "axis 180 30 90   XYQ"), "XYQ", "permutation of XYZ"),
])
def test_bad_asf_names_the_line(text13, change, needle, reason):
    bad = text13.replace(*change, 1)
    assert bad != text13
    with pytest.raises(InputError, match=reason) as info:
        parse_asf_text(bad, "13.asf")
    assert info.value.line == _line_of(bad, needle)
    assert str(info.value).startswith(f"13.asf:{info.value.line}:")


def test_limits_count_must_match_dofs(text13):
    bad = text13.replace("    dof rx ry rz\r\n    limits (-90.0 60.0)\r\n           (-90.0 90.0)\r\n"
                         "           (-90.0 90.0)\r\n  end\r\n  begin\r\n     id 26",
                         "    dof rx ry rz\r\n    limits (-90.0 60.0)\r\n           (-90.0 90.0)\r\n"
                         "  end\r\n  begin\r\n     id 26", 1)
    assert bad != text13
    with pytest.raises(InputError, match="3 dofs but 2 limit pairs"):
        parse_asf_text(bad)


def test_truncated_and_structural_errors(text13):
    cut = text13[: text13.index(":hierarchy")]
    with pytest.raises(InputError, match="no :hierarchy"):
        parse_asf_text(cut)
    mid_bone = text13[: text13.index("name rhumerus") + 20]
    with pytest.raises(InputError, match="without 'end'|truncated"):
        parse_asf_text(mid_bone)
    dup = text13.replace("name rradius", "name rhumerus", 1)
    with pytest.raises(InputError, match="defined twice"):
        parse_asf_text(dup)
    cycle = text13.replace("    rclavicle rhumerus\r\n", "    rhand rclavicle\r\n    rclavicle rhumerus\r\n")
    with pytest.raises(InputError, match="two parents|cycle"):
        parse_asf_text(cycle)
    with pytest.raises(InputError, match="empty"):
        parse_asf_text("# only a comment\n")


def test_a_direction_is_normalised_whatever_its_magnitude(text13, asf13):
    """Only the direction of ``direction`` counts: 1e308 times it is the same bone
    (squaring it would overflow), and no warning is printed."""
    import warnings

    huge = text13.replace("direction -1 -4.48953e-011 -1.03572e-027",   # rhumerus
                          "direction -1e308 0 0", 1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        skeleton = parse_asf_text(huge, "13.asf")
    np.testing.assert_array_equal(skeleton.bones["rhumerus"].direction, [-1.0, 0.0, 0.0])
    np.testing.assert_allclose(skeleton.bones["rhumerus"].direction,
                               asf13.bones["rhumerus"].direction, atol=1e-10)
