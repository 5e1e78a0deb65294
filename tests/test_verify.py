"""stx verify: read a program back, check limits, report margins (two-link test platform)."""

import json

import numpy as np
import pytest
from click.testing import CliRunner

from stx.cli.main import main
from stx.core.verification import verify_trajectory
from twolink import TwoLink, read_joint_csv


@pytest.fixture
def twolink_env(tmp_path, monkeypatch):
    """Install the two-link plugin as a distribution (a dist-info on sys.path)."""
    import importlib

    info = tmp_path / "site" / "stx_twolink-1.0.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: stx-twolink\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text("[stx]\ntwolink = twolink:Plugin\n")
    monkeypatch.syspath_prepend(str(tmp_path / "site"))
    monkeypatch.delenv("STX_DISABLE_PLUGIN_AUTOLOAD", raising=False)
    importlib.invalidate_caches()
    yield
    importlib.invalidate_caches()


def write(path, rows):
    path.write_text("t,a,b\n" + "\n".join(",".join(str(v) for v in r) for r in rows) + "\n")
    return path


def test_margins_and_speeds_by_hand(tmp_path):
    traj = read_joint_csv(write(tmp_path / "ok.csv", [(0, 0, 0), (1, 0.5, -0.25), (2, 1.5, -0.25)]))
    report = verify_trajectory(TwoLink(), traj)
    assert report.ok
    np.testing.assert_allclose(report.position_margin, [0.5, 1.75])   # 2 - 1.5 ; 2 - 0.25
    np.testing.assert_allclose(report.velocity_fraction, [1.0, 0.25])  # 1 rad/s at the limit
    np.testing.assert_allclose(report.tool_path[0], [1.0, 0, 0])


def test_violations_are_named(tmp_path):
    traj = read_joint_csv(write(tmp_path / "bad.csv", [(0, 0, 0), (0.5, 1.0, 0), (1, 2.5, 0)]))
    report = verify_trajectory(TwoLink(), traj)
    kinds = [(v["sample"], v["joint"], v["kind"]) for v in report.violations]
    assert (0, "a", "velocity") in kinds          # 2 rad/s over 1 rad/s
    assert (2, "a", "position") in kinds          # 2.5 beyond 2


def test_cli_verify(tmp_path, twolink_env):
    good = write(tmp_path / "ok.csv", [(0, 0, 0), (1, 0.5, 0)])
    result = CliRunner().invoke(main, ["verify", str(good), "--to", "twolink", "--json"])
    assert result.exit_code == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["ok"] and data["frames"] == 2
    assert data["margins"]["a"]["velocity_fraction"] == pytest.approx(0.5)
    bad = write(tmp_path / "bad.csv", [(0, 0, 0), (0.1, 0.5, 0)])
    result = CliRunner().invoke(main, ["verify", str(bad), "--to", "twolink"])
    assert result.exit_code == 1 and "VIOLATIONS" in result.stdout
    broken = tmp_path / "broken.csv"
    broken.write_text("t,a,b\n0,0,zero\n")
    result = CliRunner().invoke(main, ["verify", str(broken), "--to", "twolink"])
    assert result.exit_code == 2
    assert result.stderr.strip() == f"Error: {broken}:2: not a number"


def test_cli_verify_without_controller(tmp_path):
    f = write(tmp_path / "x.csv", [(0, 0, 0)])
    result = CliRunner().invoke(main, ["verify", str(f), "--to", "human"])
    assert result.exit_code == 2 and "'human' runs no programs to verify" in result.stderr
    # the UR5 plugin brings no controller: the generic one drives it
    assert "robots with programs: baxter, motoman, ur5" in result.stderr
