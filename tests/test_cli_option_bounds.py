"""Command-line options out of any sensible range are refused when they are parsed: one
line naming the option, exit 2, no output (found by fuzzing every option; before, these
were tracebacks, numpy warnings, or a program written and then the error)."""

import os

import pytest

from clihelpers import assert_one_line_error, run

DEMO = ["transfer", "--from", "human", "--to", "motoman"]


@pytest.mark.parametrize("extra, message", [
    (["--tol", "1e308"], "Invalid value for '--tol': 1e+308 is not in the range 0<x<=1000"),
    (["--tol", "nan"], "Invalid value for '--tol': nan is not a finite number"),
    (["--speed-scale", "nan"], "'--speed-scale': nan is not a finite number"),
    (["--bases", str(10 ** 30)], "'--bases': 1000000000000000000000000000000 is not in the "
                                 "range 1<=x<=255"),
    (["--trajectories", str(10 ** 30)], "is not in the range 10<=x<=100000"),
    (["--fps", "1e308"], "'--fps': 1e+308 is not in the range 1<=x<=10000"),
    (["--goal", "0,0,1e308"], "--goal: '1e308' is beyond +-1000 (metres or radians)"),
    (["--cell", "z>=1e308"], "--cell: 'z>=1e308': a cell side 1e+308 m from the robot's base "
                             "is beyond +-1000 m"),
    (["--store", ""], "'--store': an empty path; leave the option out for the default"),
    (["--plot", "x.txt"], "'--plot': 'x.txt' is not a .png file"),
    (["--plot", ""], "'--plot': '' is not a .png file"),
    (["--upload", "ftp://[::1/x"], "--upload: 'ftp://[::1/x' is not an ftp://HOST/PATH "
                                   "address (Invalid IPv6 URL)"),
    (["--upload", "ftp://127.0.0.1:0/x"], "has a bad port (1..65535)"),
])
def test_a_transfer_option_out_of_range_fails_before_any_work(tmp_path, extra, message):
    out = tmp_path / "D.JBI"
    result = run(*DEMO, "-o", out, *extra, env={"STX_HOME": str(tmp_path / "home")})
    assert_one_line_error(result, 2, message)
    assert not out.exists() and not (tmp_path / "home").exists()   # nothing was learned


def test_a_plot_into_a_folder_that_cannot_be_written_fails_first(tmp_path):
    afile = tmp_path / "afile"
    afile.write_text("x")
    out = tmp_path / "e.csv"
    result = run("export", "--plot", afile / "p.png", "-o", out)
    assert_one_line_error(result, 2, f"cannot write {afile / 'p.png'}: {afile} is not a "
                                     "writable folder")
    assert not out.exists()


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="needs Linux's /proc")
def test_a_plot_into_a_folder_no_file_can_be_made_in_fails_first(tmp_path):
    """/proc passes os.access for root, but no file can be made there: the probe finds
    out before the export is written. A name ending in a slash is a folder, not a PNG."""
    out = tmp_path / "e.csv"
    result = run("export", "--plot", "/proc/p.png", "-o", out)
    assert_one_line_error(result, 2, "cannot write /proc/p.png: /proc is not a writable folder")
    assert not out.exists()
    assert_one_line_error(run("export", "--plot", f"{tmp_path}/p.png/", "-o", out), 2,
                          "is not a .png file")
    assert not out.exists() and not (tmp_path / "p.png").exists()


def test_a_plot_without_matplotlib_fails_before_the_work(tmp_path, monkeypatch):
    """matplotlib is optional: without it --plot is refused when it is parsed, not after
    the program (here the export) is written."""
    import importlib.util

    find_spec = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "matplotlib" else find_spec(name, *a))
    out = tmp_path / "e.csv"
    result = run("export", "--plot", tmp_path / "p.png", "-o", out)
    assert_one_line_error(result, 2, "drawing needs matplotlib: pip install 'stx[plot]'")
    assert not out.exists()


@pytest.mark.parametrize("args, message", [
    (["encode", "--from", "human", "-o", "s.stx", "--window", "1e-300"],
     "'--window': 1e-300 is not in the range 0.01<=x<=3600"),
    (["encode", "--from", "human", "-o", "s.stx", "--seed", "-1"],
     "'--seed': -1 is not in the range 0<=x<=4294967295"),
    (["decode", "SKILL", "-o", "d.csv", "--rate", "1e9"],
     "'--rate': 1000000000.0 is not in the range 1<=x<=10000"),
    (["decode", "SKILL", "-o", "d.csv", "--time-scale", "1e308"],
     "'--time-scale': 1e+308 is not in the range 0.001<=x<=1000"),
    (["fk", "motoman", "0,0,0,0,0,0", "-p", "pulse_signs=abc"],
     "Invalid value for --param: platform 'motoman'"),
    (["fk", "motoman", "1e308,0,0,0,0,0"], "'1e308' is beyond +-1000"),
])
def test_other_commands_refuse_options_out_of_range(tmp_path, args, message):
    skill = tmp_path / "s.stx"
    skill.write_bytes(b"not parsed: the option fails first")
    args = [str(skill) if a == "SKILL" else a for a in args]
    result = run(*args, env={"STX_HOME": str(tmp_path / "home")})
    assert_one_line_error(result, 2, message)


@pytest.mark.parametrize("command", [["retime", "WAYPOINTS", "--robot", "baxter"],
                                     ["export", "WAYPOINTS"], DEMO])
def test_an_empty_output_path_is_refused(tmp_path, command):
    """Not '.: Device or resource busy' after the work."""
    waypoints = tmp_path / "w.csv"
    waypoints.write_text("s0,s1,e0,e1,w0,w1,w2\n" + "0,0,0,0.5,0,0,0\n" * 2)
    args = [str(waypoints) if a == "WAYPOINTS" else a for a in command]
    result = run(*args, "-o", "", env={"STX_HOME": str(tmp_path / "home")})
    assert_one_line_error(result, 2, "'-o' / '--output': an empty path")


def test_stx_alone_prints_its_help():
    result = run()
    assert result.exit_code == 2
    assert result.stderr.startswith("Usage: ") and "[OPTIONS] COMMAND [ARGS]..." in result.stderr
    assert "Commands:" in result.stderr and "transfer" in result.stderr


@pytest.mark.parametrize("param, message", [
    ("bogus=1", "platform 'motoman' has no parameter 'bogus'; its parameters: base_height, "
                "flange, tool_length"),
    ("pulses_per_degree=[NaN,1,1,1,1,1]", "pulses_per_degree must be 6 numbers in (0, 1e6]"),
    ("tool_length=abc", "tool_length (m) and limit_margin_deg are numbers"),
])
def test_a_platform_parameter_of_the_wrong_kind_names_the_parameters(param, message):
    result = run("fk", "motoman", "0,0,0,0,0,0", "-p", param)
    assert_one_line_error(result, 2, message)


@pytest.mark.parametrize("via, message", [
    (["motoman"], "--via motoman: it is the chain's target"),
    (["human"], "--via human: it is the chain's source"),
    (["baxter", "baxter"], "--via baxter is given twice"),
])
def test_a_via_at_an_end_or_twice_is_named(tmp_path, via, message):
    """Before: 'no chain of registrations joins human to motoman through motoman', while
    --via motoman --via baxter made the looping path human, baxter, motoman, baxter, motoman."""
    args = [a for v in via for a in ("--via", v)]
    result = run("chain", "--from", "human", "--to", "motoman", *args,
                 env={"STX_HOME": str(tmp_path / "home")})
    assert_one_line_error(result, 2, message)
    assert not (tmp_path / "home").exists()


def test_stream_applies_its_platform_parameters_to_the_robot_it_finds(tmp_path):
    """Without --robot, -p was ignored (the cell check used the default tool)."""
    from stx.adapters.baxter.controller import BaxterController
    from stx.adapters.baxter.platform import BaxterRightArm
    from baxter_paths import slow_trajectory

    arm = BaxterRightArm()
    out = BaxterController(arm).write(slow_trajectory(arm), tmp_path / "t.csv")[0]
    args = ["stream", out, "--interface", "virtual", "--channel", f"stx-p-{tmp_path.name}",
            "--no-realtime"]
    assert_one_line_error(run(*args, "-p", "bogus=1"), 2, "platform 'baxter' has no parameter "
                                                          "'bogus'; its parameters: tool_length")
    assert_one_line_error(run(*args, "-p", "tool_length=nan"), 2,
                          "tool_length must be a number in [0, 1) metres, got 'nan'")
    assert run(*args, "-p", "tool_length=0.1").exit_code == 0


def test_an_overlap_as_long_as_the_window_is_refused_before_learning(tmp_path, shared_data):
    cmu = shared_data / "cmu"
    result = run("encode", cmu / "07_05.amc", "--asf", cmu / "07.asf", "--from", "human",
                 "-o", tmp_path / "s.stx", "--window", "0.3", "--overlap", "0.3",
                 env={"STX_HOME": str(tmp_path / "home")})
    assert_one_line_error(result, 2, "--overlap: 0.3 s is not shorter than the window (0.3 s)")
    assert not (tmp_path / "home").exists() and not (tmp_path / "s.stx").exists()
    # with --nnz and no --window, the window --nnz codes with (0.3 s): the option is named
    result = run("encode", cmu / "07_05.amc", "--asf", cmu / "07.asf", "--from", "human",
                 "-o", tmp_path / "s.stx", "--nnz", "3", "--overlap", "0.3",
                 env={"STX_HOME": str(tmp_path / "home")})
    assert_one_line_error(result, 2, "--overlap: 0.3 s is not shorter than the window --nnz "
                                     "codes with (0.3 s)")
    assert not (tmp_path / "home").exists() and not (tmp_path / "s.stx").exists()


@pytest.mark.parametrize("extra, option", [
    (["--nnz", "3"], "--nnz"), (["--tol", "2"], "--tol"), (["--bases", "25"], "--bases"),
    (["--trajectories", "500"], "--trajectories"), (["--dictionary", __file__], "--dictionary")])
def test_a_coding_option_with_direct_is_refused_not_ignored(tmp_path, extra, option):
    out = tmp_path / "D.JBI"
    result = run(*DEMO, "--direct", "-o", out, *extra, env={"STX_HOME": str(tmp_path / "home")})
    assert_one_line_error(result, 2, f"{option} has no effect with --direct (it skips the "
                                     "dictionary)")
    assert not out.exists() and not (tmp_path / "home").exists()


@pytest.mark.parametrize("extra, option", [
    (["--bases", "25"], "--bases"), (["--seed", "1"], "--seed"),
    (["--trajectories", "50"], "--trajectories"), (["--store", "s"], "--store")])
def test_a_learning_option_with_a_dictionary_file_is_refused_not_ignored(tmp_path, extra,
                                                                          option):
    path = tmp_path / "p.csv"
    path.write_text("t,x,y,z\n0,0,0,0\n0.5,0.1,0,0\n1,0.2,0,0\n")
    (tmp_path / "d.npz").write_bytes(b"")  # refused before the file is opened
    result = run("encode", path, "--from", "human", "--dictionary", tmp_path / "d.npz",
                 "-o", tmp_path / "s.stx", *extra)
    assert_one_line_error(result, 2, f"{option} has no effect with --dictionary (the file's "
                                     "dictionary is used as it is)")
    assert not (tmp_path / "s.stx").exists()


def test_goal_with_direct_and_source_orientations_of_a_path_fail_before_registering(tmp_path):
    home = tmp_path / "home"
    result = run(*DEMO, "--direct", "--goal", "0.3,0,0.3", "-o", tmp_path / "D.JBI",
                 env={"STX_HOME": str(home)})
    assert_one_line_error(result, 2, "--goal needs the dictionary path")
    path = tmp_path / "p.csv"
    path.write_text("t,x,y,z\n0,0.1,0.2,0.3\n0.5,0.11,0.2,0.3\n")
    result = run("transfer", path, "--to", "motoman", "--orientation", "source",
                 "-o", tmp_path / "P.JBI", env={"STX_HOME": str(home)})
    assert_one_line_error(result, 2, "p.csv: the source has no orientations")
    assert not home.exists()   # no registration was computed first


def test_an_output_under_a_file_fails_before_any_work(tmp_path):
    """A parent that is a file, not a folder: refused when the options are read, naming
    it (it used to fail after the retiming, with "File exists")."""
    afile = tmp_path / "afile.asf"
    afile.write_text("x")
    result = run("transfer", "--to", "motoman", "-o", afile / "sub" / "X.JBI",
                 env={"STX_HOME": str(tmp_path / "h")})
    assert_one_line_error(result, 2, f"cannot write {afile / 'sub' / 'X.JBI'}: {afile} is a "
                                     "file, not a folder")
    assert not (tmp_path / "h").exists()


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="needs Linux's /proc")
def test_a_program_into_a_folder_no_file_can_be_made_in_fails_before_any_work(tmp_path):
    result = run("transfer", "--to", "motoman", "-o", "/proc/X.JBI",
                 env={"STX_HOME": str(tmp_path / "h")})
    assert_one_line_error(result, 2, "cannot write /proc/X.JBI: /proc is not a writable folder")
    assert not (tmp_path / "h").exists()


@pytest.mark.parametrize("option, value", [("--nnz", "0"), ("--tol", "0")])
def test_an_encoding_budget_of_nothing_is_refused(tmp_path, shared_data, option, value):
    out = tmp_path / "e.stx"
    result = run("encode", shared_data / "cmu" / "07_05.amc", "--from", "human", "-o", out,
                 option, value, env={"STX_HOME": str(tmp_path / "h")})
    assert_one_line_error(result, 2, f"Invalid value for '{option}'")
    assert not out.exists() and not (tmp_path / "h").exists()


def test_export_refuses_a_robot_program_format_and_joints_a_hand_path_lacks(tmp_path,
                                                                           shared_data):
    """--format names a reader of a person's recordings (a robot's tool path is no hand
    path); --all-joints needs the elbow and wrist, which a hand-path CSV has not."""
    job = tmp_path / "D.JBI"
    job.write_text("/JOB\r\n")
    result = run("export", job, "--format", "inform", "-o", tmp_path / "x.csv")
    assert_one_line_error(result, 2, "format 'inform' is a motoman program's, not a human "
                                     "recording's")
    hand = tmp_path / "hand.csv"
    assert run("export", shared_data / "cmu" / "07_05.amc", "-o", hand).exit_code == 0
    result = run("export", hand, "-o", tmp_path / "all.csv", "--all-joints")
    assert_one_line_error(result, 2, "--all-joints: the recording has no elbow or wrist points")
    assert not (tmp_path / "x.csv").exists() and not (tmp_path / "all.csv").exists()


def test_an_output_over_its_input_or_over_its_figure_is_refused(tmp_path, shared_data):
    """decode SKILL -o SKILL replaced the skill with its CSV; encode -o F --plot F kept
    only the figure: both refused before any work, the input left as it was."""
    clip = shared_data / "cmu" / "07_05.amc"
    out = tmp_path / "same.png"
    result = run("encode", clip, "--from", "human", "-o", out, "--plot", out,
                 env={"STX_HOME": str(tmp_path / "h")})
    assert_one_line_error(result, 2, f"-o and --plot are the same file ({out})")
    assert not out.exists() and not (tmp_path / "h").exists()
    skill = tmp_path / "s.stx"
    skill.write_bytes(b"not decoded")
    link = tmp_path / "link.stx"
    link.symlink_to(skill)
    result = run("decode", skill, "-o", link)
    assert_one_line_error(result, 2, f"SKILL and -o are the same file ({link})")
    assert skill.read_bytes() == b"not decoded"
