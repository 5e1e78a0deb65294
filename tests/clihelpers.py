"""Run the real ``stx`` entry point in-process and capture its output."""

import json

from click.testing import CliRunner

from stx.cli.main import main


def run(*args, input=None, env=None):
    """Invoke ``stx ARGS``; returns click's Result (exit_code, stdout, stderr)."""
    return CliRunner().invoke(main, [str(a) for a in args], input=input, env=env,
                              catch_exceptions=False)


def run_json(*args):
    result = run(*args, "--json")
    assert result.exit_code == 0, result.stderr
    return json.loads(result.stdout)


def assert_one_line_error(result, code=2, contains=""):
    assert result.exit_code == code, (result.exit_code, result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("Error: ")
    assert "Traceback" not in result.stderr
    assert contains in lines[0], lines[0]


#: Small dictionaries keep the suite fast; the CLI's default is the thesis's 10,000.
LEARN = ["--trajectories", "1000"]


def transfer_json(home, *args):
    """``stx transfer ARGS --json`` with the store ``home``, learning small dictionaries;
    the report (asserting exit 0)."""
    # --direct and a skill source learn nothing, and say so
    learn = [] if "--direct" in args or any(str(a).endswith(".stx") for a in args) else LEARN
    result = run("transfer", *args, *learn, "--json", env={"STX_HOME": str(home)})
    assert result.exit_code == 0, result.stderr
    return json.loads(result.stdout)
