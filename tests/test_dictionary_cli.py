"""stx learn / encode / decode / library (requirement 6), end to end through the real CLI."""

import json

import numpy as np
import pytest
from clihelpers import assert_one_line_error, run, run_json
from dictionary_helpers import reach_path, robot_path

from stx.core.dictionary.pathcsv import read_path_csv, write_path_csv

SMALL = ("--trajectories", "300", "--bases", "25")


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    root = tmp_path_factory.mktemp("store")
    out = run_json("learn", "--platform", "motoman", *SMALL, "--store", root)
    assert out["learned"] is True
    return root


@pytest.fixture()
def robot_csv(tmp_path):
    return write_path_csv(robot_path(), tmp_path / "robot.csv")


def test_learn_reports_and_then_finds_the_stored_dictionary(store):
    again = run_json("learn", "--platform", "motoman", *SMALL, "--store", store)
    assert again["learned"] is False
    assert again["n_bases"] == 25 and again["samples"] == 33 and again["trajectories"] == 300
    assert again["path"].startswith(str(store))
    text = run("learn", "--platform", "motoman", *SMALL, "--store", store)
    assert text.exit_code == 0 and again["dictionary_id"] in text.stdout


def test_learn_shows_progress_while_learning(tmp_path):
    result = run("learn", "--platform", "motoman", "--trajectories", "50", "--store", tmp_path)
    assert result.exit_code == 0
    assert "learning motoman dictionary" in result.stderr


def test_encode_decode_round_trip_on_a_csv_path(store, robot_csv, tmp_path):
    skill = tmp_path / "s.stx"
    out = run_json("encode", robot_csv, "--from", "motoman", "-o", skill, *SMALL,
                   "--store", store, "--tol", "1")
    assert out["bytes"] == skill.stat().st_size
    assert out["rmse"] < 0.002 and out["max_error"] >= out["rmse"]
    assert out["compression"] > 3
    decoded_csv = tmp_path / "d.csv"
    dec = run_json("decode", skill, "-o", decoded_csv, "--store", store)
    assert dec["rows"] == len(robot_path()) and dec["dictionary_id"] == out["dictionary_id"]
    original, decoded = read_path_csv(robot_csv), read_path_csv(decoded_csv)
    np.testing.assert_allclose(decoded.t, original.t, atol=1e-6)    # row by row
    error = np.linalg.norm(decoded.positions - original.positions, axis=1)
    assert np.sqrt(np.mean(error ** 2)) == pytest.approx(out["rmse"], abs=2e-6)
    header = decoded_csv.read_text().splitlines()[0]
    assert header == "t,x,y,z"


def test_decode_with_new_goal_and_rate(store, tmp_path):
    csv = write_path_csv(reach_path(), tmp_path / "reach.csv")
    skill = tmp_path / "r.stx"
    run_json("encode", csv, "--from", "motoman", "-o", skill, *SMALL, "--store", store)
    out_csv = tmp_path / "g.csv"
    dec = run_json("decode", skill, "-o", out_csv, "--store", store, "--goal", "0.7,0.15,0.32",
                   "--rate", "50", "--time-scale", "2")
    np.testing.assert_allclose(dec["end"], [0.7, 0.15, 0.32], atol=1e-6)
    path = read_path_csv(out_csv)
    assert path.t[-1] == pytest.approx(4.0) and len(path) == 201


def test_nnz_budget_and_plots(store, robot_csv, tmp_path):
    pytest.importorskip("matplotlib")
    skill = tmp_path / "n.stx"
    out = run_json("encode", robot_csv, "--from", "motoman", "-o", skill, *SMALL, "--store",
                   store, "--nnz", "4", "--plot", tmp_path / "rec.png")
    assert out["nnz"] <= 4 * out["windows"]
    assert (tmp_path / "rec.png").read_bytes()[:4] == b"\x89PNG"
    run_json("decode", skill, "-o", tmp_path / "x.csv", "--store", store, "--goal", "0.5,0,0.4",
             "--plot", tmp_path / "goal.png")
    assert (tmp_path / "goal.png").stat().st_size > 1000
    out = run_json("learn", "--platform", "motoman", *SMALL, "--store", store,
                   "--plot", tmp_path / "bases.png")
    assert (tmp_path / "bases.png").stat().st_size > 1000


def test_library_add_and_stats(store, robot_csv, tmp_path):
    lib = tmp_path / "lib"
    skills = []
    for k, (seconds, seed) in enumerate([(3.0, 5), (2.0, 6), (4.0, 7)]):
        csv = write_path_csv(robot_path(seconds, seed=seed), tmp_path / f"p{k}.csv")
        skills.append(tmp_path / f"s{k}.stx")
        run_json("encode", csv, "--from", "motoman", "-o", skills[-1], *SMALL, "--store", store)
    result = run("library", "add", lib, *skills[:2], "--store", store)
    assert result.exit_code == 0, result.stderr
    added = run_json("library", "add", lib, *skills[1:], "--store", store)
    assert added == {"library": str(lib), "skills": [
        {"file": str(lib / "s1.stx"), "action": "unchanged"},
        {"file": str(lib / "s2.stx"), "action": "added"}]}
    stats = run_json("library", "stats", lib)
    assert stats["skills"] == 3 and stats["n_bases"] == 25
    frames = 301 + 201 + 401
    assert stats["frames"] == frames and stats["raw_bytes"] == 12 * frames
    assert stats["dictionary_bytes"] == 25 * 33 * 3 * 8
    assert stats["library_bytes"] == stats["dictionary_bytes"] + stats["skills_bytes"]
    assert stats["skills_bytes"] == sum(r["bytes"] for r in stats["per_skill"])
    # decoding finds the dictionary inside the library folder
    dec = run_json("decode", lib / "s0.stx", "-o", tmp_path / "l.csv", "--store", tmp_path / "none")
    assert dec["rows"] == 301


def test_errors_are_one_line(store, robot_csv, tmp_path):
    skill = tmp_path / "s.stx"
    run_json("encode", robot_csv, "--from", "motoman", "-o", skill, *SMALL, "--store", store)
    # a skill from another dictionary
    other = tmp_path / "other"
    run_json("learn", "--platform", "motoman", "--trajectories", "60", "--store", other)
    foreign = next((other / "dictionaries").glob("*.npz"))
    assert_one_line_error(run("decode", skill, "-o", tmp_path / "x.csv", "--dictionary", foreign),
                          contains="coded with dictionary")
    # a truncated skill file
    data = skill.read_bytes()
    (tmp_path / "cut.stx").write_bytes(data[: len(data) // 2])
    assert_one_line_error(run("decode", tmp_path / "cut.stx", "-o", tmp_path / "y.csv",
                              "--store", store), contains="cut.stx")
    # dictionary not found
    assert_one_line_error(run("decode", skill, "-o", tmp_path / "z.csv", "--store", tmp_path / "e"),
                          contains="was not found")
    # a CSV with NaN
    bad = tmp_path / "nan.csv"
    bad.write_text("t,x,y,z\n0,0,0,0\n0.1,nan,0,0\n")
    assert_one_line_error(run("encode", bad, "--from", "motoman", "-o", tmp_path / "n.stx",
                              *SMALL, "--store", store), contains="nan.csv:3")
    assert_one_line_error(run("encode", robot_csv, "--from", "motoman", "-o", skill, "--nnz", "3",
                              "--tol", "1", "--store", store), contains="not both")
    assert_one_line_error(run("decode", skill, "-o", tmp_path / "q.csv", "--store", store,
                              "--goal", "1,2"), contains="3 values")
    assert not (tmp_path / "q.csv").exists()
    assert_one_line_error(run("library", "stats", tmp_path), contains="no dictionary.npz")


def test_encode_a_cmu_clip_lines_up_with_export(shared_data, tmp_path):
    clip = shared_data / "cmu" / "07_05.amc"
    store = tmp_path / "store"
    skill = tmp_path / "walk.stx"
    out = run_json("encode", clip, "--from", "human", "-o", skill, "--trajectories", "300",
                   "--store", store)
    assert out["frames"] == 517 and out["platform"] == "human"
    exported = tmp_path / "e.csv"
    assert run("export", clip, "-o", exported).exit_code == 0
    decoded = tmp_path / "d.csv"
    run_json("decode", skill, "-o", decoded, "--store", store)
    a, b = exported.read_text().splitlines(), decoded.read_text().splitlines()
    assert len(a) == len(b) and a[0] == b[0]
    assert [r.split(",")[0] for r in a] == [r.split(",")[0] for r in b]
    error = np.linalg.norm(read_path_csv(exported).positions - read_path_csv(decoded).positions,
                           axis=1)
    assert np.sqrt(np.mean(error ** 2)) == pytest.approx(out["rmse"], abs=1e-5)
    raw = run_json("encode", clip, "--from", "human", "-o", tmp_path / "raw.stx", "--raw",
                   "--trajectories", "300", "--store", store)
    assert raw["rmse"] > out["rmse"]     # the unfiltered path has the capture's jitter
    assert json.loads(json.dumps(raw))["frames"] == 517


def test_a_bar_finished_and_told_done_again_is_drawn_once(capfd):
    """The learner reports its last iteration, then 'done' once more: one bar, not two."""
    from stx.cli.common import Progress

    progress = Progress()
    for done in (1, 2, 3, 3):
        progress(done, 3, "learning the human dictionary")
    progress(1, 2, "retiming for motoman")
    progress(2, 2, "retiming for motoman")
    err = capfd.readouterr().err
    assert err.count("learning the human dictionary") == 1
    assert err.count("retiming for motoman") == 1


def test_a_tolerance_not_met_is_said_and_a_window_past_the_clip_refused(store, robot_csv,
                                                                        tmp_path):
    skill = tmp_path / "s.stx"
    loose = run_json("encode", robot_csv, "--from", "motoman", "-o", skill, *SMALL,
                     "--store", store, "--tol", "5")
    assert loose["tolerance"] == 0.005 and loose["tolerance_met"] is True
    # 25 bases cannot code the path to a micrometre: the skill is written, and that said
    tight = run("encode", robot_csv, "--from", "motoman", "-o", skill, *SMALL, "--store", store,
                "--tol", "0.001")
    assert tight.exit_code == 0 and skill.exists()
    (warning,) = tight.stderr.strip().splitlines()
    assert warning.startswith("Warning: the reconstruction's RMS ")
    assert warning.endswith(" mm is above the 0.001 mm tolerance: 25 bases cannot code this "
                            "path that closely (a shorter --window or more --bases may)")
    budget = run_json("encode", robot_csv, "--from", "motoman", "-o", skill, *SMALL,
                      "--store", store, "--nnz", "3")
    assert budget["tolerance"] is None and budget["tolerance_met"] is None
    duration = read_path_csv(robot_csv).duration
    result = run("encode", robot_csv, "--from", "motoman", "-o", tmp_path / "w.stx", *SMALL,
                 "--store", store, "--window", "3600")
    assert_one_line_error(result, 2, f"3600 s is longer than the clip ({duration:.3g} s)")
    assert not (tmp_path / "w.stx").exists()


def test_a_decoded_path_of_more_than_a_day_at_100_hz_is_refused(store, robot_csv, tmp_path):
    skill = tmp_path / "s.stx"
    run_json("encode", robot_csv, "--from", "motoman", "-o", skill, *SMALL, "--store", store)
    duration = read_path_csv(robot_csv).duration * 1000
    rows = duration * 10_000 + 1
    assert rows > 86400 * 100
    out = tmp_path / "d.csv"
    result = run("decode", skill, "-o", out, "--store", store, "--time-scale", "1000",
                 "--rate", "10000")
    assert_one_line_error(result, 2, f"{duration:.6g} s at 10000 Hz is {rows:.3g} rows; a "
                                     f"decoded path holds at most 8,640,000")
    assert not out.exists()
    fine = run_json("decode", skill, "-o", out, "--store", store, "--time-scale", "1000",
                    "--rate", "100")
    assert fine["rows"] == pytest.approx(duration * 100 + 1, abs=1)
