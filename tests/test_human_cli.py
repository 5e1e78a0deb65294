"""``stx inspect`` and ``stx export`` (issue 3, req. 6 and 7) and third-party readers (req. 5)."""

import csv
import json

import numpy as np
import pytest

from clihelpers import assert_one_line_error, run, run_json
from stx.plugins.registry import load_registry


@pytest.fixture(scope="module")
def cmu(shared_data):
    return shared_data / "cmu"


def test_inspect_json_of_a_cmu_clip(cmu):
    info = run_json("inspect", cmu / "13_17.amc")
    assert info["frames"] == 4840 and info["fps"] == 120.0
    assert info["duration"] == pytest.approx(4839 / 120)
    assert info["bones"] == ["rclavicle", "rhumerus", "rradius", "rwrist", "rhand"]
    assert info["glitches_repaired"] == 1
    hand = info["hand_range"]
    assert set(hand) >= {"min", "max", "span"}
    np.testing.assert_allclose(hand["span"], np.subtract(hand["max"], hand["min"]))
    arm = 0.056444 * (6.1067 + 3.63052 + 1.81526 + 0.583848)
    assert 0.8 * arm < hand["reach_max"] <= arm + 1e-6
    assert info["notes"]["asf_source"] == "found beside the clip"


def test_inspect_text_and_fps_and_asf(cmu, tmp_path):
    result = run("inspect", cmu / "14_10.amc")
    assert result.exit_code == 0, result.stderr
    assert "4239 frames at 120 Hz" in result.stdout and "glitches repaired: 1 (3096-3112)" in result.stdout
    info = run_json("inspect", cmu / "14_10.amc", "--fps", "60", "--asf", cmu / "13.asf")
    assert info["fps"] == 60.0 and info["duration"] == pytest.approx(4238 / 60)
    assert info["notes"]["asf"].endswith("13.asf")


def test_inspect_a_kinect_recording(shared_data):
    info = run_json("inspect", shared_data / "kinect" / "msrc12" / "P1_1_6A_p19.csv")
    assert info["format"] == "msrc12" and info["fps"] == 30.0
    assert info["bones"] == ["shoulder", "elbow", "wrist", "hand"]


def _read_csv(path):
    with open(path, newline="") as handle:
        rows = list(csv.reader(handle))
    return rows[0], np.array(rows[1:], dtype=float)


def test_export_csv(cmu, tmp_path):
    out = tmp_path / "arm.csv"
    result = run("export", cmu / "13_17.amc", "-o", out)
    assert result.exit_code == 0, result.stderr
    header, table = _read_csv(out)
    assert header == ["t", "x", "y", "z"] and table.shape == (4840, 4)
    np.testing.assert_allclose(table[:, 0], np.arange(4840) / 120, atol=1e-6)
    from stx.adapters.human.cmu import read_amc

    rec = read_amc(cmu / "13_17.amc")
    np.testing.assert_allclose(table[:, 1:], rec.path.positions, atol=1e-6)
    raw = tmp_path / "raw.csv"
    assert run("export", cmu / "13_17.amc", "--raw", "-o", raw).exit_code == 0
    assert not np.allclose(_read_csv(raw)[1], table, atol=1e-6)
    full = tmp_path / "all.csv"
    assert run("export", cmu / "13_17.amc", "--all-joints", "-o", full).exit_code == 0
    header, table = _read_csv(full)
    assert header == ["t", "x", "y", "z", "elbow_x", "elbow_y", "elbow_z",
                      "wrist_x", "wrist_y", "wrist_z"]
    upper = np.linalg.norm(table[:, 4:7] - rec.path.landmarks["shoulder"], axis=1)
    np.testing.assert_allclose(upper, 0.3447, atol=2e-4)


def test_export_of_a_one_frame_clip_is_refused(cmu, tmp_path):
    lines = (cmu / "07_05.amc").read_text().splitlines()
    one = tmp_path / "one.amc"
    one.write_text("\n".join(lines[:lines.index("2")]) + "\n")      # the header and frame 1
    assert run("inspect", one, "--asf", cmu / "07.asf").exit_code == 0
    out = tmp_path / "one.csv"
    result = run("export", one, "--asf", cmu / "07.asf", "-o", out)
    assert_one_line_error(result, 2, "one.amc: the clip has 1 frame; a path file needs at least "
                                     "2 (nothing written)")
    assert not out.exists()


def test_plot_writes_a_png(cmu, tmp_path):
    png = tmp_path / "path.png"
    assert run("export", cmu / "07_05.amc", "-o", tmp_path / "a.csv", "--plot", png).exit_code == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    png2 = tmp_path / "inspect.png"
    assert run("inspect", cmu / "07_05.amc", "--plot", png2).exit_code == 0
    assert png2.stat().st_size > 1000


def _write(tmp_path, name, data):
    path = tmp_path / name
    path.write_bytes(data)
    return path


@pytest.mark.parametrize("edit, reason, line", [
    (lambda t: t.replace("rradius 99.2521", "rradius 99.2521 1", 1), "has 2 values, expected 1", 14),
    (lambda t: t.replace("rfingers 7.12502", "rnose 7.12502", 1), "'rnose' is not a moving bone", 17),
    (lambda t: t.replace("rhumerus -28.1507", "rhumerus NaN", 1), "not finite", 13),
    (lambda t: t.replace("rhumerus -28.1507", "rhumerus x", 1), "'x' is not a number", 13),
    (lambda t: t[: t.index("rradius", 2000)], "lacks bone", None),
])
def test_bad_clips_give_one_line_errors(cmu, tmp_path, edit, reason, line):
    text = "\n".join((cmu / "13_17.amc").read_bytes().decode().split("\n")[:3 + 30 * 3]) + "\n"
    bad = _write(tmp_path, "13_17.amc", edit(text).encode())
    for command in (["inspect", bad, "--asf", cmu / "13.asf"],
                    ["export", bad, "--asf", cmu / "13.asf", "-o", tmp_path / "o.csv"]):
        result = run(*command)
        assert_one_line_error(result, 2, reason)
        if line is not None:
            assert f"13_17.amc:{line}: " in result.stderr
    assert not (tmp_path / "o.csv").exists()  # nothing written on failure


def test_empty_binary_and_unknown_files(tmp_path, cmu):
    assert_one_line_error(run("inspect", _write(tmp_path, "e.amc", b"")), 2, "empty")
    binary = _write(tmp_path, "b.amc", b":FULLY-SPECIFIED\n:DEGREES\n1\nroot \x00\x00\n")
    assert_one_line_error(run("inspect", binary, "--asf", cmu / "13.asf"), 2, "binary")
    assert_one_line_error(run("inspect", cmu / "13.asf"), 2, "no reader")
    assert run("inspect", tmp_path / "missing.amc").exit_code == 2


READER_PLUGIN = '''
import numpy as np
from stx.core import CartesianPath, InputError, Recording
from stx.plugins import hookimpl

class HandTrace:
    """'# hand-trace' then lines 't x y z' (a third-party human format)."""
    name = "hand-trace"
    platform_name = "human"
    extensions = (".trace",)

    def claims(self, path, head):
        return head.startswith(b"# hand-trace")

    def read(self, path, platform=None, asf=None, fps=None, raw=False, **options):
        rows = np.loadtxt(path, comments="#", ndmin=2)
        return Recording("human", CartesianPath(rows[:, 0], rows[:, 1:4], frame="human"),
                         source=str(path), notes={"format": self.name, "fps": 10.0,
                                                  "frames": len(rows)})

@hookimpl
def stx_readers():
    return [HandTrace]
'''


def test_a_third_party_package_adds_a_reader(tmp_path, monkeypatch):
    """stx_readers: a distribution's reader is found by content and used by stx inspect."""
    from test_plugins import make_distribution

    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delenv("STX_DISABLE_PLUGIN_AUTOLOAD", raising=False)
    make_distribution(tmp_path, "stx-hand-trace", "stx_hand_trace", READER_PLUGIN)
    trace = _write(tmp_path, "wave.dat", b"# hand-trace\n0 0 0 0.3\n0.1 0.1 0 0.3\n0.2 0.2 0.1 0.3\n")
    reg = load_registry()
    assert {"amc", "msrc12", "hand-trace"} <= {c.name for c in reg.readers()}
    assert reg.reader_for(trace).name == "hand-trace"
    info = run_json("inspect", trace)
    assert info["format"] == "hand-trace" and info["frames"] == 3
    assert info["hand_range"]["span"] == pytest.approx([0.2, 0.1, 0.0])
    out = tmp_path / "o.csv"
    assert run("export", trace, "-o", out).exit_code == 0
    assert out.read_text().splitlines()[0] == "t,x,y,z"
    json.dumps(info)
