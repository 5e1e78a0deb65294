"""Skill files and path CSVs as transfer sources: what the sweep of stop 20 found.

Everything here is refused or read when the source is loaded, before any
registration, so a small motoman dictionary is enough (no robot program is made).
"""

import dataclasses
import json
import os
import zipfile

import numpy as np
import pytest
from clihelpers import assert_one_line_error, run
from dictionary_helpers import robot_path, small_dictionary

from stx.core.dictionary import encode_path, read_skill, write_skill
from stx.core.dictionary.pathcsv import read_path_csv
from stx.core.dictionary.store import dictionary_dir
from stx.core.errors import InputError
from stx.plugins.registry import load_registry
from stx.plugins.transfer import Transfer


@pytest.fixture(scope="module")
def coded(tmp_path_factory):
    """A motoman skill and its dictionary, in a library-like folder."""
    folder = tmp_path_factory.mktemp("skills")
    dictionary = small_dictionary()
    dictionary.save(folder / "dictionary.npz")
    skill = encode_path(robot_path(seconds=2.0), dictionary, tol=1e-3, window=0.3)
    return write_skill(skill, folder / "circle.stx"), dictionary


def edited(source, destination, edit):
    """``source`` re-zipped as ``destination`` with ``edit(document)`` applied to skill.json,
    its dictionary.npz copied beside it."""
    (destination.parent / "dictionary.npz").write_bytes(
        (source.parent / "dictionary.npz").read_bytes())
    with zipfile.ZipFile(source) as src, zipfile.ZipFile(destination, "w") as dst:
        for name in src.namelist():
            data = src.read(name)
            if name == "skill.json":
                document = json.loads(data)
                edit(document)
                data = json.dumps(document).encode()
            dst.writestr(name, data)
    return destination


def test_a_path_csv_with_an_implausible_coordinate_is_refused_at_its_line(tmp_path):
    """A coordinate of 1e5 m made the Lasso return NaN (a traceback from encode and
    transfer); one beyond 1000 m is now refused where it is read."""
    rows = ["t,x,y,z"] + [f"{0.01 * k:.2f},0.1,0.2,0.3" for k in range(5)]
    rows[3] = "0.02,1e5,0.2,0.3"
    (tmp_path / "spike.csv").write_text("\n".join(rows) + "\n")
    with pytest.raises(InputError, match=r"spike.csv:4: coordinate 100000 m is beyond "
                                         r"\+-1000 m"):
        read_path_csv(tmp_path / "spike.csv")
    result = run("encode", tmp_path / "spike.csv", "--from", "motoman", "-o", tmp_path / "s.stx")
    assert_one_line_error(result, 2, "spike.csv:4: coordinate 100000 m is beyond +-1000 m")
    rows[3] = "0.02,999.5,0.2,0.3"  # within the bound: read
    (tmp_path / "far.csv").write_text("\n".join(rows) + "\n")
    assert read_path_csv(tmp_path / "far.csv").positions[2, 0] == 999.5


def test_a_parameter_given_twice_is_refused_not_the_last_taken():
    result = run("fk", "motoman", "0", "0", "0", "0", "0", "0", "-p", "tool_length=0.12",
                 "-p", "tool_length=0.05")
    assert_one_line_error(result, 2, "Invalid value for --param: tool_length is given twice")


def test_a_skill_s_platform_must_be_its_dictionary_s(coded, tmp_path):
    """A skill saying 'human' with a motoman dictionary was decoded as a human path."""
    skill_file, dictionary = coded
    forged = edited(skill_file, tmp_path / "forged.stx",
                    lambda d: d.update(platform="human", frame="human"))
    t = Transfer(load_registry(), store=tmp_path / "store")
    with pytest.raises(InputError, match=f"forged.stx: dictionary {dictionary.id} is for "
                                         "platform 'motoman', not the skill's 'human'"):
        t.load(forged)
    result = run("decode", forged, "-o", tmp_path / "f.csv")
    assert_one_line_error(result, 2, "forged.stx: dictionary")
    assert not (tmp_path / "f.csv").exists()


def test_a_skill_s_dictionary_may_be_given_and_must_be_its_own(coded, tmp_path):
    skill_file, dictionary = coded
    alone = tmp_path / "alone.stx"
    alone.write_bytes(skill_file.read_bytes())       # no dictionary beside it
    t = Transfer(load_registry(), store=tmp_path / "store")
    with pytest.raises(InputError, match=r"alone.stx: dictionary [0-9a-f]+ was not found .*"
                                         r"'stx learn --platform motoman'.*--dictionary FILE"):
        t.load(alone)
    recording = t.load(alone, dictionary=dictionary)
    assert recording.platform == "motoman" and recording.coded[1] is dictionary
    other = small_dictionary(seed=1)
    with pytest.raises(InputError, match=f"alone.stx: this skill was coded with dictionary "
                                         f"{dictionary.id}, not {other.id}"):
        t.load(alone, dictionary=other)


def test_a_damaged_dictionary_beside_a_skill_is_named_as_damaged(coded, tmp_path):
    skill_file, _ = coded
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "circle.stx").write_bytes(skill_file.read_bytes())
    whole = (skill_file.parent / "dictionary.npz").read_bytes()
    (tmp_path / "lib" / "dictionary.npz").write_bytes(whole[: len(whole) // 2])
    with pytest.raises(InputError, match=r"lib/dictionary.npz is damaged \("):
        Transfer(load_registry(), store=tmp_path / "store").load(tmp_path / "lib" / "circle.stx")


def test_a_damaged_dictionary_in_the_store_is_named_as_damaged(coded, tmp_path):
    skill_file, _ = coded
    alone = tmp_path / "alone.stx"
    alone.write_bytes(skill_file.read_bytes())       # its dictionary only in the store
    store = tmp_path / "store"
    folder = dictionary_dir(store)
    folder.mkdir(parents=True)
    whole = (skill_file.parent / "dictionary.npz").read_bytes()
    (folder / "motoman-0123.npz").write_bytes(whole)
    assert Transfer(load_registry(), store=store).load(alone).coded is not None
    (folder / "motoman-0123.npz").write_bytes(whole[: len(whole) // 2])
    with pytest.raises(InputError, match=r"was not found \(looked in .*; \S*motoman-0123.npz "
                                         r"is damaged \("):
        Transfer(load_registry(), store=store).load(alone)


def test_options_that_do_not_apply_to_a_skill_are_refused(coded, tmp_path):
    skill_file, _ = coded
    out = tmp_path / "C.JBI"
    env = {"STX_HOME": str(tmp_path / "home")}
    for extra, message in [
            (["--asf", __file__], "circle.stx: --asf says whose arm a human skill is; this "
                                  "skill is of platform 'motoman'"),
            (["--bases", "3"], "--bases has no effect with a skill file"),
            (["--trajectories", "50"], "--trajectories has no effect with a skill file"),
            (["--direct"], "circle.stx: a skill file is its codes, which --direct would skip")]:
        result = run("transfer", skill_file, "--to", "motoman", "-o", out, *extra, env=env)
        assert_one_line_error(result, 2, message)
    assert not out.exists() and not (tmp_path / "home").exists()  # refused before any work


def test_a_skill_records_the_arm_it_was_measured_on(tmp_path, shared_data):
    """stx encode --asf: the skill keeps the ASF (absolute), and its transfer registers
    that arm; where the file is missing it warns and takes the default arm."""
    from stx.adapters.human.demo import builtin_demonstration
    from stx.core.dictionary.pathcsv import write_path_csv

    asf = shared_data / "cmu" / "13.asf"
    csv_file = write_path_csv(builtin_demonstration().path, tmp_path / "demo.csv")
    skill_file = tmp_path / "demo.stx"
    result = run("encode", csv_file, "--from", "human", "--asf", asf, "-o", skill_file,
                 "--trajectories", "200", "--bases", "8", "--store", tmp_path / "store")
    assert result.exit_code == 0, result.stderr
    skill = read_skill(skill_file)
    assert skill.platform_parameters == {"asf": os.path.abspath(asf)}
    t = Transfer(load_registry(), store=tmp_path / "store")
    recording = t.load(skill_file)
    registry = load_registry()
    assert t.source_platform(recording).parameters == registry.platform("human", asf=asf).parameters
    moved = write_skill(dataclasses.replace(skill, platform_parameters={"asf": "/no/such.asf"}),
                        tmp_path / "moved.stx")
    with pytest.warns(UserWarning, match=r"moved.stx: the skill was measured on human with "
                                         r"asf=/no/such.asf, which cannot be built here"):
        recording = t.load(moved)
    assert t.source_platform(recording).parameters == registry.platform("human").parameters
    # the built-in arm's skill records nothing
    plain = tmp_path / "plain.stx"
    assert run("encode", csv_file, "--from", "human", "-o", plain, "--trajectories", "200",
               "--bases", "8", "--store", tmp_path / "store").exit_code == 0
    assert read_skill(plain).platform_parameters == {}
    assert "platform_parameters" not in json.loads(zipfile.ZipFile(plain).read("skill.json"))


@pytest.mark.parametrize("edit, message", [
    (lambda d: d["time"].update(t0=1e300), r"has an impossible time base \(t0 1e\+300"),
    (lambda d: d["time"].update(t0="0"), "field 'time.t0' is '0', expected a number"),
    (lambda d: d["time"].update(n_samples=200.5), "field 'n_samples' is 200.5, expected a "
                                                  "whole number"),
    (lambda d: d["time"].update(n_samples=10 ** 30), r"has an impossible time base \(t0 0, "
                                                      r"1e\+30 samples"),
    (lambda d: d.update(frame=""), "field 'frame' is empty"),
    (lambda d: d.update(stats={"rmse": "abc"}), "field 'stats.rmse' is 'abc', expected metres"),
    (lambda d: d.update(budget=[1]), "field 'budget' is \\[1\\], expected an object"),
    (lambda d: d.update(platform_parameters=[1]), "field 'platform_parameters' is \\[1\\]"),
])
def test_implausible_or_mistyped_skill_fields_are_refused(coded, tmp_path, edit, message):
    skill_file, _ = coded
    with pytest.raises(InputError, match="bad.stx: skill.json: " + message):
        read_skill(edited(skill_file, tmp_path / "bad.stx", edit))


def test_implausible_skill_arrays_are_refused(coded, tmp_path):
    skill_file, _ = coded
    skill = read_skill(skill_file)
    far = write_skill(dataclasses.replace(skill, anchor=np.array([1e300, 0.0, 0.0])),
                      tmp_path / "far.stx")
    with pytest.raises(InputError, match=r"far.stx: anchor.npy: has a coordinate of 1e\+300 m"):
        read_skill(far)
    stamps = skill.original_times() + 0.25
    shifted = write_skill(dataclasses.replace(skill, dt=None, times=stamps), tmp_path / "s.stx")
    with pytest.raises(InputError, match=r"s.stx: times.npy: time stamps run from 0.25 s "
                                         r"\(t0 is 0 s\)"):
        read_skill(shifted)
    assert np.array_equal(read_skill(write_skill(dataclasses.replace(
        skill, t0=0.25, dt=None, times=stamps), tmp_path / "ok.stx")).original_times(), stamps)


def test_a_skill_whose_frame_is_its_platform_s_alias_is_read(coded, tmp_path):
    skill_file, _ = coded
    alias = edited(skill_file, tmp_path / "alias.stx", lambda d: d.update(platform="hp3jc", frame="hp3jc"))
    recording = Transfer(load_registry(), store=tmp_path).load(alias)
    assert recording.platform == "motoman"


def test_a_coarse_skill_is_warned_about_when_it_is_a_source(coded, tmp_path):
    """A skill coded with no codes (nnz=0) reproduces its motion to centimetres; its
    transfer says so (a robot program would follow the skill, not the motion)."""
    import warnings

    _, dictionary = coded
    coarse = encode_path(robot_path(seconds=2.0), dictionary, nnz=0, window=0.3)
    assert coarse.stats["rmse"] > 0.01
    path = write_skill(coarse, tmp_path / "coarse.stx")
    dictionary.save(tmp_path / "dictionary.npz")
    t = Transfer(load_registry(), store=tmp_path / "store")
    with pytest.warns(UserWarning, match=r"coarse.stx: the skill reproduces the motion it was "
                                         r"coded from to \d+\.\d mm RMS only \(its budget: "
                                         r"\{'nnz': 0\}\)"):
        t.load(path)
    fine = encode_path(robot_path(seconds=2.0), dictionary, tol=1e-3, window=0.3)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        t.load(write_skill(fine, tmp_path / "fine.stx"))
