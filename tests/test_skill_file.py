"""The .stx skill file (requirement 5) and its bad input (requirement 8)."""

import io
import json
import zipfile

import numpy as np
import pytest
from dictionary_helpers import robot_path, small_dictionary

from stx.core.dictionary.skill import decode_skill, encode_path
from stx.core.dictionary.skillfile import read_skill, skill_to_bytes, write_skill
from stx.core.errors import InputError


@pytest.fixture(scope="module")
def skill():
    return encode_path(robot_path(), small_dictionary(), tol=0.001)


def members(data: bytes) -> dict:
    with zipfile.ZipFile(io.BytesIO(data)) as archive:
        return {name: archive.read(name) for name in archive.namelist()}


def rezip(files: dict) -> bytes:
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as archive:
        for name, data in files.items():
            archive.writestr(name, data)
    return buffer.getvalue()


def test_round_trip_is_exact(skill, tmp_path):
    path = write_skill(skill, tmp_path / "a.stx")
    again = read_skill(path)
    np.testing.assert_array_equal(again.support, skill.support)
    np.testing.assert_array_equal(again.values, skill.values)
    np.testing.assert_array_equal(again.anchor, skill.anchor)
    assert again.window == skill.window and again.dictionary_id == skill.dictionary_id
    assert again.platform == "motoman" and again.stats == skill.stats
    d = small_dictionary()
    np.testing.assert_array_equal(decode_skill(again, d).positions, decode_skill(skill, d).positions)


def test_file_is_a_zip_of_json_and_npy_without_pickles(skill):
    files = members(skill_to_bytes(skill))
    assert set(files) == {"skill.json", "support.npy", "values.npy", "anchor.npy"}
    document = json.loads(files["skill.json"])
    assert document["format"] == "stx-skill" and document["dictionary_id"] == skill.dictionary_id
    assert document["window"]["duration"] == skill.window.duration
    assert document["time"]["dt"] == pytest.approx(0.01)
    for name in ("support.npy", "values.npy", "anchor.npy"):
        assert np.load(io.BytesIO(files[name]), allow_pickle=False).dtype != object
    # packed support: K bits per window
    packed = np.load(io.BytesIO(files["support.npy"]))
    assert packed.size == int(np.ceil(skill.support.size / 8))


@pytest.mark.parametrize("cut", [0, 10, 100, 0.5, -20, -1])
def test_truncated_files_are_clear_errors(skill, tmp_path, cut):
    data = skill_to_bytes(skill)
    n = int(len(data) * cut) if isinstance(cut, float) else cut % len(data) if cut < 0 else cut
    (tmp_path / "t.stx").write_bytes(data[:n])
    with pytest.raises(InputError, match="t.stx"):
        read_skill(tmp_path / "t.stx")


def test_flipped_bytes_are_caught(skill, tmp_path):
    data = bytearray(skill_to_bytes(skill))
    rng = np.random.default_rng(0)
    caught = 0
    for _ in range(60):
        broken = bytearray(data)
        i = int(rng.integers(len(broken)))
        broken[i] ^= 0xFF
        (tmp_path / "f.stx").write_bytes(bytes(broken))
        try:
            again = read_skill(tmp_path / "f.stx")
        except InputError:
            caught += 1
            continue
        # a flip in a zip field that nothing reads leaves the content intact
        np.testing.assert_array_equal(again.values, skill.values)
        np.testing.assert_array_equal(again.support, skill.support)
    assert caught > 30


def test_not_a_zip_and_empty_files(tmp_path):
    (tmp_path / "e.stx").write_bytes(b"")
    (tmp_path / "x.stx").write_text("t,x,y,z\n0,0,0,0\n")
    for name in ("e.stx", "x.stx"):
        with pytest.raises(InputError, match="not an stx skill file"):
            read_skill(tmp_path / name)


@pytest.mark.parametrize("edit, message", [
    (lambda f: f.pop("values.npy"), "values.npy: missing"),
    (lambda f: f.update({"skill.json": b"{not json"}), "not valid JSON"),
    (lambda f: f.update({"skill.json": json.dumps({"format": "other"}).encode()}), "not an stx skill"),
    (lambda f: f.update({"values.npy": _npy(np.full(3, np.nan, np.float16))}), "values.npy"),
    (lambda f: f.update({"values.npy": _npy(np.zeros(1, np.float64))}), "float16"),
    (lambda f: f.update({"anchor.npy": _npy(np.array([0.0, np.inf, 0.0]))}), "non-finite"),
    (lambda f: f.update({"support.npy": _npy(np.zeros(2, np.uint8))}), "shape"),
    # bytes that are no .npy at all: numpy would take them for a pickle and say so
    (lambda f: f.update({"values.npy": b"garbage, not an array"}),
     r"values.npy: is not a .npy array \(no NUMPY header\)$"),
])
def test_damaged_members_are_named(skill, tmp_path, edit, message):
    files = members(skill_to_bytes(skill))
    edit(files)
    (tmp_path / "d.stx").write_bytes(rezip(files))
    with pytest.raises(InputError, match=message):
        read_skill(tmp_path / "d.stx")


def test_pickled_arrays_are_refused(skill, tmp_path):
    files = members(skill_to_bytes(skill))
    buffer = io.BytesIO()
    np.save(buffer, np.array([{"evil": 1}], dtype=object), allow_pickle=True)
    files["values.npy"] = buffer.getvalue()
    (tmp_path / "p.stx").write_bytes(rezip(files))
    with pytest.raises(InputError, match="values.npy"):
        read_skill(tmp_path / "p.stx")


def test_json_that_disagrees_with_the_arrays_is_refused(skill, tmp_path):
    files = members(skill_to_bytes(skill))
    document = json.loads(files["skill.json"])
    document["n_windows"] += 1
    files["skill.json"] = json.dumps(document).encode()
    (tmp_path / "w.stx").write_bytes(rezip(files))
    with pytest.raises(InputError, match="w.stx"):
        read_skill(tmp_path / "w.stx")


def _npy(array):
    buffer = io.BytesIO()
    np.save(buffer, array, allow_pickle=False)
    return buffer.getvalue()


@pytest.mark.parametrize("dt", [0.0, -0.01])
def test_a_time_step_that_is_not_positive_is_refused(skill, tmp_path, dt):
    files = members(skill_to_bytes(skill))
    document = json.loads(files["skill.json"])
    document["time"]["dt"] = dt
    files["skill.json"] = json.dumps(document).encode()
    (tmp_path / "t.stx").write_bytes(rezip(files))
    with pytest.raises(InputError, match=r"skill.json: has an impossible time base .*dt "
                                         r"-?0(\.01)?\): the time step must be positive"):
        read_skill(tmp_path / "t.stx")


def test_a_skill_of_several_samples_needs_a_time_step(skill):
    import dataclasses

    with pytest.raises(InputError, match="needs a positive time step, got dt 0.0"):
        dataclasses.replace(skill, dt=0.0, times=None)
