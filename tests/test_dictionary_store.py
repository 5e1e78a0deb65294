"""Dictionary files and the store: keys, atomic npz files, ids, lookups."""

import numpy as np
import pytest
from dictionary_helpers import SMALL, small_dictionary

from stx.adapters.motoman import MotomanHP3JC
from stx.core.dictionary.model import MotionDictionary
from stx.core.dictionary.store import (default_store, dictionary_path, find_dictionary,
                                       load_or_learn)
from stx.core.dictionary.learning import learning_params
from stx.core.errors import InputError


def test_default_store_follows_stx_home_and_xdg(monkeypatch, tmp_path):
    monkeypatch.setenv("STX_HOME", str(tmp_path / "home"))
    assert default_store() == tmp_path / "home"
    monkeypatch.delenv("STX_HOME")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    assert default_store() == tmp_path / "cache" / "stx"


def test_key_depends_on_platform_definition_and_parameters(tmp_path):
    robot = MotomanHP3JC()
    params = learning_params(**SMALL)
    base = dictionary_path(robot, params, tmp_path)
    assert base.parent == tmp_path / "dictionaries" and base.name.startswith("motoman-")
    assert dictionary_path(robot, params, tmp_path) == base
    assert dictionary_path(robot, learning_params(**{**SMALL, "seed": 1}), tmp_path) != base
    other_tool = MotomanHP3JC(tool_length=0.2)
    assert other_tool.definition() != robot.definition()
    assert dictionary_path(other_tool, params, tmp_path) != base


def test_load_or_learn_learns_once_then_loads(tmp_path):
    robot = MotomanHP3JC()
    calls = []
    first = load_or_learn(robot, tmp_path, progress=lambda done, total: calls.append(done),
                          **{k: v for k, v in SMALL.items()})
    assert calls and calls[-1] == SMALL["max_iter"]
    calls.clear()
    second = load_or_learn(robot, tmp_path, progress=lambda done, total: calls.append(done),
                           **SMALL)
    assert not calls                                   # loaded, not learned again
    assert second.id == first.id
    np.testing.assert_array_equal(second.components, first.components)
    files = list((tmp_path / "dictionaries").iterdir())
    assert len(files) == 1 and files[0].suffix == ".npz"


def test_learning_is_seeded():
    a, b = small_dictionary(), small_dictionary()
    assert a is b or a.id == b.id
    assert small_dictionary(seed=1).id != a.id


def test_file_round_trip_and_no_pickles(tmp_path):
    d = small_dictionary()
    path = d.save(tmp_path / "d.npz")
    with np.load(path, allow_pickle=False) as data:     # loads without pickle
        assert {"components", "meta"} <= set(data.files)
    again = MotionDictionary.load(path)
    assert again.id == d.id and again.platform == "motoman" and again.params == d.params
    np.testing.assert_array_equal(again.atoms, d.atoms)


def test_corrupt_dictionary_files_are_refused(tmp_path):
    d = small_dictionary()
    data = d.to_bytes()
    (tmp_path / "cut.npz").write_bytes(data[: len(data) // 2])
    with pytest.raises(InputError, match="cut.npz"):
        MotionDictionary.load(tmp_path / "cut.npz")
    (tmp_path / "garbage.npz").write_bytes(b"garbage bytes")  # numpy: "pickled data"
    with pytest.raises(InputError) as caught:
        MotionDictionary.load(tmp_path / "garbage.npz")
    assert str(caught.value) == f"{tmp_path / 'garbage.npz'}: not an stx dictionary (not an " \
                                ".npz archive)"
    np.savez(tmp_path / "foreign.npz", x=np.zeros(3))
    with pytest.raises(InputError, match="not an stx dictionary"):
        MotionDictionary.load(tmp_path / "foreign.npz")
    # content altered behind its id
    with np.load(d.save(tmp_path / "ok.npz")) as z:
        parts = {k: z[k] for k in z.files}
    parts["components"] = parts["components"] * 1.01
    np.savez(tmp_path / "altered.npz", **parts)
    with pytest.raises(InputError, match="does not match its id"):
        MotionDictionary.load(tmp_path / "altered.npz")


def test_find_dictionary_by_id(tmp_path):
    d = small_dictionary()
    d.save(tmp_path / "dictionaries" / "motoman-x.npz")
    assert find_dictionary(d.id, tmp_path).id == d.id
    lib = tmp_path / "lib"
    lib.mkdir()
    d.save(lib / "dictionary.npz")
    assert find_dictionary(d.id, tmp_path / "empty", also=[lib]).id == d.id
    with pytest.raises(InputError, match="was not found"):
        find_dictionary("0123456789abcdef", tmp_path)


def test_unknown_learning_parameters_are_refused():
    with pytest.raises(InputError, match="unknown learning parameter"):
        learning_params(n_layers=3)
    with pytest.raises(InputError, match="crop"):
        learning_params(crop=[0.5, 0.2])
    with pytest.raises(InputError, match="at least 2"):
        learning_params(n_trajectories=1)
