"""stx library add checks every skill before it changes anything (all or nothing)."""

import pytest
from clihelpers import assert_one_line_error, run, run_json
from dictionary_helpers import robot_path, small_dictionary

from stx.core.dictionary.library import add_skills
from stx.core.dictionary.skill import encode_path
from stx.core.dictionary.skillfile import write_skill
from stx.core.errors import InputError


@pytest.fixture(scope="module")
def kit(tmp_path_factory):
    """A dictionary file, three of its skills (two named box.stx in two folders), and a
    skill of another dictionary."""
    root = tmp_path_factory.mktemp("kit")
    d, other = small_dictionary(), small_dictionary(seed=1)
    (root / "w").mkdir()
    (root / "other").mkdir()
    return {
        "dict": d.save(root / "d.npz"),
        "a": write_skill(encode_path(robot_path(2.0, seed=5), d, tol=0.002), root / "w" / "a.stx"),
        "box": write_skill(encode_path(robot_path(2.0, seed=6), d, tol=0.002),
                           root / "w" / "box.stx"),
        "box2": write_skill(encode_path(robot_path(3.0, seed=7), d, tol=0.002),
                            root / "other" / "box.stx"),
        "foreign": write_skill(encode_path(robot_path(2.0, seed=5), other, tol=0.002),
                               root / "w" / "foreign.stx"),
    }


@pytest.fixture()
def add(kit):
    """``stx library add LIB SKILL... --dictionary D.npz [EXTRA...]``."""
    def invoke(lib, *skills, extra=()):
        return run("library", "add", lib, *skills, "--dictionary", kit["dict"], *extra)
    return invoke


def snapshot(folder):
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def test_a_bad_skill_leaves_a_new_library_unmade(kit, add, tmp_path):
    bad = tmp_path / "bad.stx"
    bad.write_bytes(b"not a zip")
    lib = tmp_path / "lib"
    assert_one_line_error(add(lib, kit["a"], bad), 2, "bad.stx: not an stx skill file")
    assert not lib.exists()


def test_a_bad_or_foreign_skill_leaves_an_existing_library_as_it_was(kit, add, tmp_path):
    lib = tmp_path / "lib"
    assert add(lib, kit["a"]).exit_code == 0
    before = snapshot(lib)
    bad = tmp_path / "bad.stx"
    bad.write_bytes(b"not a zip")
    assert_one_line_error(add(lib, kit["box"], bad), 2, "bad.stx")
    assert_one_line_error(run("library", "add", lib, kit["box"], kit["foreign"]), 2,
                          "foreign.stx: skill was coded with dictionary")
    assert snapshot(lib) == before


def test_skills_of_two_dictionaries_are_refused_together(kit, tmp_path):
    lib = tmp_path / "lib"
    result = run("library", "add", lib, kit["a"], kit["foreign"], "--store", tmp_path / "none")
    assert_one_line_error(result, 2, "a library has one dictionary")
    assert not lib.exists()


def test_two_inputs_with_one_name_are_refused_naming_both(kit, add, tmp_path):
    lib = tmp_path / "lib"
    result = add(lib, kit["box"], kit["box2"])
    assert_one_line_error(result, 2, "would both be added as box.stx")
    assert str(kit["box"]) in result.stderr and str(kit["box2"]) in result.stderr
    assert not lib.exists()
    # the same file twice is one skill
    result = add(lib, kit["box"], kit["box"])
    assert result.exit_code == 0, result.stderr
    assert sorted(p.name for p in lib.iterdir()) == ["box.stx", "dictionary.npz"]


def test_a_different_skill_of_the_same_name_needs_replace(kit, add, tmp_path):
    lib = tmp_path / "lib"
    assert add(lib, kit["box"]).exit_code == 0
    assert_one_line_error(add(lib, kit["a"], kit["box2"]), 2,
                          "already holds a different skill box.stx (give --replace")
    assert sorted(p.name for p in lib.iterdir()) == ["box.stx", "dictionary.npz"]
    assert (lib / "box.stx").read_bytes() == kit["box"].read_bytes()
    # an identical skill is left alone, quietly
    result = add(lib, kit["box"])
    assert result.exit_code == 0 and result.stdout.startswith("unchanged "), result.stdout
    result = add(lib, kit["box2"], extra=["--replace"])
    assert result.exit_code == 0 and result.stdout.startswith("replaced "), result.stdout
    assert (lib / "box.stx").read_bytes() == kit["box2"].read_bytes()


def test_a_skill_not_named_stx_lands_as_stx_and_is_counted(kit, add, tmp_path):
    txt = tmp_path / "e13.txt"
    txt.write_bytes(kit["a"].read_bytes())
    lib = tmp_path / "lib"
    result = add(lib, txt)
    assert result.exit_code == 0, result.stderr
    assert result.stdout.strip() == f"added {lib / 'e13.stx'}"
    assert sorted(p.name for p in lib.iterdir()) == ["dictionary.npz", "e13.stx"]
    stats = run_json("library", "stats", lib)
    assert stats["skills"] == 1 and stats["per_skill"][0]["skill"] == "e13.stx"


def test_add_skills_asks_for_a_dictionary_only_for_a_new_library(kit, tmp_path):
    asked = []
    d = small_dictionary()

    def find(dictionary_id, path):
        asked.append(dictionary_id)
        return d

    lib = tmp_path / "lib"
    assert add_skills(lib, [kit["a"]], find=find) == [(lib / "a.stx", "added")]
    assert add_skills(lib, [kit["box"]], find=find) == [(lib / "box.stx", "added")]
    assert asked == [d.id]
    with pytest.raises(InputError, match="a library has one dictionary"):
        add_skills(lib, [kit["foreign"]], find=find)
