"""stx register and stx chain: JSON keys, caching, plots, one-line errors."""

import json

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from clihelpers import assert_one_line_error, run, run_json
from stx.adapters.motoman import MotomanHP3JC
from stx.core import Sim3

KEYS = {"scale", "rotation", "translation", "rms", "inlier_fraction", "iterations"}


@pytest.fixture(scope="module")
def clouds(tmp_path_factory):
    folder = tmp_path_factory.mktemp("clouds")
    robot = MotomanHP3JC()
    q = np.random.default_rng(0).uniform(robot.limits.lower, robot.limits.upper, size=(1500, 6))
    p = robot.tool_positions(q)
    true = Sim3(1.7, Rotation.from_euler("xyz", [20, -10, 35], degrees=True).as_matrix(),
                [0.2, -0.1, 0.4])
    np.save(folder / "p.npy", p)
    target = true.apply(p)[::2]
    np.savetxt(folder / "q.csv", target, delimiter=",", header="x,y,z", comments="")
    guess = true @ Sim3(1.05, Rotation.from_euler("z", 8, degrees=True).as_matrix(), [0, 0, 0])
    (folder / "guess.json").write_text(json.dumps(guess.to_dict()))
    return folder, true


def test_clouds_register_to_the_known_similarity(clouds):
    folder, true = clouds
    out = run_json("register", "--source-cloud", folder / "p.npy", "--target-cloud",
                   folder / "q.csv", "--init", folder / "guess.json")
    assert KEYS <= set(out)
    assert Sim3.from_dict(out).allclose(true, atol=1e-6)
    assert np.shape(out["rotation"]) == (3, 3) and len(out["translation"]) == 3
    assert out["rms"] < 1e-6 and out["inlier_fraction"] > 0.45 and out["iterations"] >= 1


def test_without_a_guess_centroids_and_extents_are_aligned(clouds, tmp_path):
    folder, _ = clouds
    p = np.load(folder / "p.npy")
    np.save(tmp_path / "q.npy", 2.0 * p + [0.1, 0.2, 0.3])
    out = run_json("register", "--source-cloud", folder / "p.npy", "--target-cloud", tmp_path / "q.npy")
    assert Sim3.from_dict(out).allclose(Sim3(2.0, np.eye(3), [0.1, 0.2, 0.3]), atol=1e-8)


def test_a_plot_shows_both_clouds(clouds, tmp_path):
    folder, _ = clouds
    png = tmp_path / "fig.png"
    result = run("register", "--source-cloud", folder / "p.npy", "--target-cloud", folder / "q.csv",
                 "--init", folder / "guess.json", "--plot", png)
    assert result.exit_code == 0, result.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000
    assert "rms" in result.stdout and "scale" in result.stdout


@pytest.mark.parametrize("content, suffix, message", [
    ("x,y,z\n0,0,0\n1,0\n", ".csv", "q.csv:3: 2 values, expected x, y, z"),
    ("0,0,0\n1,0,0\nnan,1,1\n", ".csv", "q.csv:3: non-finite"),
    ("0,0,0\n1,1,1\n2,2,2\n3,3,3\n", ".csv", "collinear"),
    ("1,2,3\n1,2,3\n", ".csv", "at least 3"),
    ("0,0,0\nabc,1,2\n", ".csv", "q.csv:2: 'abc,1,2' is not three numbers"),
    ("0,0,0\n", ".xyz", "unknown cloud format '.xyz'"),
    ("not numpy", ".npy", "q.npy: not a readable .npy array"),
])
def test_bad_clouds_are_one_line_errors(clouds, tmp_path, content, suffix, message):
    folder, _ = clouds
    bad = tmp_path / f"q{suffix}"
    bad.write_text(content)
    result = run("register", "--source-cloud", folder / "p.npy", "--target-cloud", bad)
    assert_one_line_error(result, 2, message)


def test_a_nan_in_an_npy_cloud_names_the_row(clouds, tmp_path):
    folder, _ = clouds
    p = np.load(folder / "p.npy")
    p[7, 1] = np.nan
    np.save(tmp_path / "nan.npy", p)
    result = run("register", "--source-cloud", tmp_path / "nan.npy", "--target-cloud", folder / "q.csv")
    assert_one_line_error(result, 2, "nan.npy: row 7 is not finite")


def test_a_plot_in_an_unknown_format_is_an_input_error(clouds, tmp_path):
    folder, _ = clouds
    result = run("register", "--source-cloud", folder / "p.npy", "--target-cloud", folder / "q.csv",
                 "--init", folder / "guess.json", "--plot", tmp_path / "fig.nosuch")
    assert_one_line_error(result, 2, "fig.nosuch")


def test_divergence_is_exit_1(clouds, tmp_path):
    folder, _ = clouds
    p = np.load(folder / "p.npy")
    (tmp_path / "far.json").write_text(json.dumps(Sim3(1.0, np.eye(3), [0, 0, 0]).to_dict()))
    np.save(tmp_path / "tiny.npy", 0.001 * p)
    result = run("register", "--source-cloud", folder / "p.npy", "--target-cloud", tmp_path / "tiny.npy",
                 "--init", tmp_path / "far.json")
    assert_one_line_error(result, 1, "diverged")


@pytest.mark.parametrize("args", [
    [],
    ["--from", "motoman"],
    ["--from", "motoman", "--to", "baxter", "--source-cloud", "x.npy"],
    ["--from", "motoman", "--to", "baxter", "--init-from-standard", "motoman,baxter"],
])
def test_usage_errors(args, tmp_path):
    (tmp_path / "x.npy").write_bytes(b"")
    result = run("register", *[a if a != "x.npy" else tmp_path / a for a in args])
    assert_one_line_error(result, 2)


def test_a_bad_guess_file_names_itself(clouds, tmp_path):
    folder, _ = clouds
    (tmp_path / "g.json").write_text('{"scale": 1, "rotation": [[1, 0, 0]], "translation": [0, 0, 0]}')
    result = run("register", "--source-cloud", folder / "p.npy", "--target-cloud", folder / "q.csv",
                 "--init", tmp_path / "g.json")
    assert_one_line_error(result, 2, "g.json")


def test_standard_motions_seed_a_cloud_registration(tmp_path):
    from stx.adapters.baxter import BaxterRightArm
    from stx.core.registration import guess_from_correspondences, matched_paths

    moto, bax = MotomanHP3JC(), BaxterRightArm()
    np.save(tmp_path / "m.npy", moto.potential_trajectories(100, 10, seed=1).reshape(-1, 3))
    np.save(tmp_path / "b.npy", bax.potential_trajectories(100, 10, seed=1).reshape(-1, 3))
    out = run_json("register", "--source-cloud", tmp_path / "m.npy", "--target-cloud",
                   tmp_path / "b.npy", "--init-from-standard", "motoman,baxter")
    assert Sim3.from_dict(out["init"]).allclose(guess_from_correspondences(*matched_paths(moto, bax)[:2]))
    assert 1.2 < out["scale"] < 1.8


def test_platforms_register_once_and_chain_uses_the_cache(tmp_path):
    store = tmp_path / "home"
    first = run_json("register", "--from", "motoman", "--to", "baxter", "--store", store)
    assert KEYS <= set(first) and first["origin"] == "computed"
    assert first["source"] == "motoman" and first["target"] == "baxter"
    assert 1.2 < first["scale"] < 1.8 and 0.5 < first["inlier_fraction"] <= 1
    again = run_json("register", "--from", "motoman", "--to", "baxter", "--store", store)
    assert again["origin"] == "cached" and again["scale"] == first["scale"]
    chain = run_json("chain", "--from", "baxter", "--to", "motoman", "--store", store)
    assert KEYS | {"path"} <= set(chain) and chain["path"] == ["baxter", "motoman"]
    assert Sim3.from_dict(chain).allclose(Sim3.from_dict(first).inverse(), atol=1e-12)
    assert chain["cached"] == ["motoman->baxter"]
    text = run("chain", "--from", "motoman", "--to", "baxter", "--store", store)
    assert text.exit_code == 0 and "path: motoman -> baxter" in text.stdout
    longer = run_json("register", "--from", "motoman", "--from-param", "tool_length=0.2",
                      "--to", "baxter", "--store", store)
    assert longer["origin"] == "computed" and longer["key"] != first["key"]
    result = run("chain", "--from", "motoman", "--to", "nosuch", "--store", store)
    assert_one_line_error(result, 2, "unknown platform 'nosuch'")
