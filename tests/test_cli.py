import subprocess
import sys

import numpy as np
import pytest

from clihelpers import assert_one_line_error, run, run_json
from stx.cli.main import _command_modules


def test_version():
    result = run("--version")
    assert result.exit_code == 0 and result.stdout.startswith("stx, version ")


@pytest.mark.parametrize("command", sorted(_command_modules()))
def test_every_command_has_help(command):
    result = run(command, "--help")
    assert result.exit_code == 0, result.stderr
    assert "Usage: " in result.stdout


def test_top_level_help_lists_commands_without_heavy_imports():
    code = ("import sys\nfrom stx.cli.main import main\n"
            "try:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
            "heavy = [m for m in ('numpy', 'scipy', 'casadi', 'sklearn', 'pluggy', 'stx.adapters') "
            "if m in sys.modules]\nprint('HEAVY', heavy)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "HEAVY []" in out.stdout, out.stdout
    assert "platforms" in out.stdout and "fk" in out.stdout


def test_platforms_json():
    data = run_json("platforms")
    by_name = {p["name"]: p for p in data["platforms"]}
    assert by_name["motoman"]["aliases"] == ["hp3jc"]
    assert by_name["motoman"]["joints"] == ["s", "l", "u", "r", "b", "t"]
    assert by_name["baxter"]["joints"] == ["s0", "s1", "e0", "e1", "w0", "w1", "w2"]
    assert by_name["baxter"]["distribution"] == "stx"
    assert set(by_name["motoman"]) >= {"name", "aliases", "joints", "distribution"}
    # the parameters --to-param and -p take, with the defaults of the reference sheets
    assert by_name["motoman"]["parameters"]["tool_length"] == 0.045
    assert by_name["motoman"]["parameters"]["base_height"] == 0.157
    assert by_name["baxter"]["parameters"] == {"tool_length": 0.229525, "frame": "base"}
    assert by_name["human"]["parameters"] == {"asf": None}


def test_platforms_text():
    result = run("platforms")
    assert result.exit_code == 0
    assert "motoman (alias hp3jc): 6 joints s,l,u,r,b,t [stx]" in result.stdout
    assert "    parameters (-p, --to-param, --from-param): tool_length=0.229525, frame=base\n" \
        in result.stdout


def test_fk_json_at_the_zero_pose():
    data = run_json("fk", "hp3jc", "0,0,0,0,0,0")
    np.testing.assert_allclose(data["position"], [0.405, 0, 0.447], atol=1e-12)
    assert np.asarray(data["rotation"]).shape == (3, 3)
    data = run_json("fk", "motoman", "0", "0", "0", "0", "0", "0", "--all-joints")
    np.testing.assert_allclose(data["joints"]["b"], [0.27, 0, 0.447], atol=1e-12)
    assert list(data["joints"]) == ["s", "l", "u", "r", "b", "t"]


def test_fk_degrees_and_negative_angles():
    rad = run_json("fk", "motoman", "0,-0.5235987755982988,0,0,0,0")
    deg = run_json("fk", "motoman", "0,-30,0,0,0,0", "--degrees")
    np.testing.assert_allclose(rad["position"], deg["position"], atol=1e-12)


def test_fk_platform_parameters():
    data = run_json("fk", "motoman", "0,0,0,0,0,0", "-p", "tool_length=0.1")
    np.testing.assert_allclose(data["position"], [0.46, 0, 0.447], atol=1e-12)


def test_fk_text_output():
    result = run("fk", "motoman", "0,0,0,0,0,0")
    assert result.exit_code == 0
    assert result.stdout.split() == ["tool:", "0.405000", "0.000000", "0.447000", "(m)"]


@pytest.mark.parametrize("args, contains", [
    (("fk", "motoman", "1,2"), "needs 6 values, got 2"),
    (("fk", "motoman", "1,2,3,4,5,x"), "'x' is not a number"),
    (("fk", "motoman", "1,2,3,4,5,nan"), "not a finite number"),
    (("fk", "robot9", "1"), "unknown platform 'robot9'"),
    (("fk", "motoman", "0,0,0,0,0,0", "-p", "wings=2"), "wings"),
    (("fk", "motoman", "0,0,0,0,0,0", "-p", "tool_length=-3"), "tool"),
    (("fk",), "Missing argument"),
    (("nosuchcommand",), "No such command"),
    (("platforms", "--jsn"), "No such option"),
])
def test_bad_arguments_give_one_line_and_exit_code_2(args, contains):
    assert_one_line_error(run(*args), 2, contains)
