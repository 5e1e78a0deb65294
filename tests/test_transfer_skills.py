"""Skill files (.stx) as transfer sources (issue 6 req. 7): their own codes decoded,
towards a new goal, with the dictionary beside them or in the store."""

import json

import numpy as np
import pytest

from clihelpers import LEARN, assert_one_line_error, run, transfer_json as transfer
from stx.core import InputError
from stx.plugins.transfer import Transfer


@pytest.fixture(scope="module")
def home(tmp_path_factory):
    """One store of registrations and dictionaries for the whole module."""
    return tmp_path_factory.mktemp("stx_home")


@pytest.fixture(scope="module")
def demo_skill(home, tmp_path_factory):
    """The built-in demonstration's hand path coded as a skill file (stx encode), on the
    dictionary the transfers of this module learn."""
    from stx.adapters.human.demo import builtin_demonstration
    from stx.core.dictionary.pathcsv import write_path_csv

    folder = tmp_path_factory.mktemp("skills")
    csv_file = write_path_csv(builtin_demonstration().path, folder / "demo_path.csv")
    skill = folder / "wipe.stx"
    result = run("encode", csv_file, "--from", "human", "-o", skill, "--window", "0.5",
                 "--overlap", "0.25", *LEARN, env={"STX_HOME": str(home)})
    assert result.exit_code == 0, result.stderr
    return skill


def test_a_skill_file_is_a_source_whose_own_codes_are_decoded(demo_skill, home, tmp_path):
    """stx transfer SKILL.stx: the skill's codes are decoded (not its path coded again), so
    the registered path is the decoded skill mapped by the transform, to rounding."""
    from stx.core.dictionary import decode_skill, find_dictionary, read_skill
    from stx.plugins.registry import load_registry

    skill = read_skill(demo_skill)
    dictionary = find_dictionary(skill.dictionary_id, home)
    decoded = decode_skill(skill, dictionary)
    t = Transfer(load_registry(), store=home, dictionary_params={"n_trajectories": 1000})
    recording = t.load(demo_skill)
    assert recording.platform == "human" and recording.coded[0].nnz == skill.nnz
    np.testing.assert_array_equal(recording.path.positions, decoded.positions)
    result = t.run(recording, "motoman", tmp_path / "SKILL.JBI", orientation="free")
    report = result.report
    np.testing.assert_allclose(result.target_path.positions,
                               result.transform.apply(decoded.positions), atol=1e-12)
    assert report["codes"] == skill.nnz and report["dictionary"] == skill.dictionary_id
    assert report["reconstruction_rmse"] == skill.stats["rmse"] < 1e-3
    assert report["frames"] == skill.n_samples and report["reachable_fraction"] == 1.0
    assert report["max_deviation"] < 2e-3
    # the command line: the skill's platform is the source without --from, and the job verifies
    out = tmp_path / "WIPE.JBI"
    cli_report = transfer(home, demo_skill, "--to", "motoman", "--orientation", "free", "-o", out)
    assert cli_report["from"] == "human" and cli_report["codes"] == skill.nnz
    verified = run("verify", out, "--to", "motoman", "--json")
    assert verified.exit_code == 0 and json.loads(verified.stdout)["ok"]


def test_a_skill_source_moves_to_a_new_goal(demo_skill, home, tmp_path):
    from stx.core import Sim3
    from stx.plugins.registry import load_registry

    plain = transfer(home, demo_skill, "--to", "motoman", "--orientation", "free",
                     "-o", tmp_path / "A.JBI")
    end = Sim3.from_dict(plain["transform"]).apply(
        Transfer(load_registry(), store=home).load(demo_skill).path.positions[-1])
    goal = end + np.array([0.0, 0.03, -0.02])
    out = tmp_path / "G.JBI"
    transfer(home, demo_skill, "--to", "motoman", "--orientation", "free", "--goal",
             ",".join(map(str, goal)), "-o", out)
    reg = load_registry()
    q = reg.controller("motoman").read(out).positions
    assert np.linalg.norm(reg.platform("motoman").tool_positions(q[-1]) - goal) < 3e-3


def test_a_skill_s_dictionary_is_found_beside_it_and_its_arm_given_by_asf(demo_skill, home,
                                                                         tmp_path, shared_data):
    from stx.core.dictionary import find_dictionary, read_skill
    from stx.core.dictionary.library import add_skills
    from stx.plugins.registry import load_registry

    skill = read_skill(demo_skill)
    library = tmp_path / "lib"
    add_skills(library, [demo_skill], find_dictionary(skill.dictionary_id, home))
    empty = Transfer(load_registry(), store=tmp_path / "empty")
    recording = empty.load(library / "wipe.stx")   # the library's dictionary.npz
    assert recording.coded[1].id == skill.dictionary_id
    asf = shared_data / "cmu" / "13.asf"
    with_asf = empty.load(library / "wipe.stx", asf=asf)
    assert empty.source_platform(with_asf).parameters == \
        load_registry().platform("human", asf=asf).parameters
    with pytest.raises(InputError, match=r"dictionary [0-9a-f]+ was not found .*beside it"):
        empty.load(demo_skill)                     # neither beside it nor in that store


@pytest.mark.parametrize("extra, message", [
    (["--from", "baxter"], "wipe.stx: the skill is of platform 'human', not 'baxter'"),
    (["--fps", "30"], "wipe.stx: a skill file is already coded: --fps does not apply"),
    (["--raw"], "wipe.stx: a skill file is already coded: --raw does not apply"),
    (["--nnz", "3"], "a skill file's codes are used as they are: --nnz and --tol code a "
                     "recording"),
])
def test_a_skill_source_refuses_what_does_not_apply(demo_skill, home, tmp_path, extra, message):
    out = tmp_path / "X.JBI"
    result = run("transfer", demo_skill, "--to", "motoman", "-o", out, *extra,
                 env={"STX_HOME": str(home)})
    assert_one_line_error(result, 2, message)
    assert not out.exists()


def test_a_skill_of_a_platform_no_plugin_provides_is_refused(demo_skill, tmp_path):
    import zipfile

    with zipfile.ZipFile(demo_skill) as src, zipfile.ZipFile(tmp_path / "odd.stx", "w") as dst:
        for name in src.namelist():
            data = src.read(name)
            if name == "skill.json":
                document = json.loads(data)
                document["platform"] = "nosuch"
                data = json.dumps(document).encode()
            dst.writestr(name, data)
    result = run("transfer", tmp_path / "odd.stx", "--to", "motoman", "-o", tmp_path / "O.JBI",
                 env={"STX_HOME": str(tmp_path / "home")})
    assert_one_line_error(result, 2, "odd.stx: the skill is of platform 'nosuch': unknown "
                                     "platform 'nosuch'")


def test_a_repacked_skill_is_read_and_a_damaged_one_gets_the_skill_reader_s_error(
        demo_skill, home, tmp_path):
    import zipfile

    from stx.plugins.registry import load_registry

    t = Transfer(load_registry(), store=home)
    with zipfile.ZipFile(demo_skill) as src, zipfile.ZipFile(tmp_path / "rev.stx", "w") as dst:
        for name in reversed(src.namelist()):        # skill.json no longer first
            dst.writestr(name, src.read(name))
    np.testing.assert_array_equal(t.load(tmp_path / "rev.stx").path.positions,
                                  t.load(demo_skill).path.positions)
    (tmp_path / "cut.stx").write_bytes(demo_skill.read_bytes()[:1000])
    with pytest.raises(InputError, match="cut.stx: not an stx skill file: it is not a "
                                         "complete zip archive"):
        t.load(tmp_path / "cut.stx")


@pytest.mark.parametrize("n_samples, dt, message", [
    (3701, 1.0, "the skill lasts 3700 s; stx transfers at most 3600 s"),
    (10 ** 8, 1e-5, "the skill has 100,000,000 samples, more than an hour at 2000 Hz")])
def test_a_skill_too_long_or_too_dense_is_refused_before_it_is_decoded(
        demo_skill, tmp_path, n_samples, dt, message):
    """Windows agree with the duration, so only these limits stop a decode of
    gigabytes (no codes: the path would be the start point held)."""
    import dataclasses

    from stx.core.dictionary import read_skill, write_skill
    from stx.plugins.registry import load_registry

    skill = read_skill(demo_skill)
    span = dt * (n_samples - 1)
    windows = skill.window.count(span)
    long = dataclasses.replace(skill, n_samples=n_samples, dt=dt, times=None,
                               support=np.zeros((windows, skill.n_bases), bool),
                               values=np.zeros(0, np.float16))
    path = write_skill(long, tmp_path / "long.stx")
    with pytest.raises(InputError, match=message):
        Transfer(load_registry(), store=tmp_path / "empty").load(path)
