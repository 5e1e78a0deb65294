"""The skill library directory (requirement 5): one dictionary, many skills, sizes in bytes."""

import pytest
from dictionary_helpers import robot_path, small_dictionary

from stx.core.dictionary.library import add_to_library, library_stats
from stx.core.dictionary.skill import encode_path
from stx.core.dictionary.skillfile import write_skill
from stx.core.errors import InputError


def test_library_holds_one_dictionary(tmp_path):
    d, other = small_dictionary(), small_dictionary(seed=1)
    mine = write_skill(encode_path(robot_path(), d, tol=0.002), tmp_path / "mine.stx")
    theirs = write_skill(encode_path(robot_path(), other, tol=0.002), tmp_path / "theirs.stx")
    lib = tmp_path / "lib"
    add_to_library(lib, mine, d)
    assert (lib / "dictionary.npz").is_file() and (lib / "mine.stx").is_file()
    with pytest.raises(InputError, match="a library has one dictionary"):
        add_to_library(lib, theirs, other)
    with pytest.raises(InputError, match="coded with dictionary"):
        add_to_library(lib, theirs, d)
    # a foreign skill dropped in by hand is reported by stats
    (lib / "theirs.stx").write_bytes(theirs.read_bytes())
    with pytest.raises(InputError, match="theirs.stx"):
        library_stats(lib)


def test_stats_follow_the_thesis_comparison_in_bytes(tmp_path):
    d = small_dictionary()
    lib = tmp_path / "lib"
    skills = [encode_path(robot_path(s, seed=k), d, tol=0.002)
              for k, s in enumerate([2.0, 3.0, 5.0])]
    for k, skill in enumerate(skills):
        add_to_library(lib, write_skill(skill, tmp_path / f"{k}.stx"), d)
    stats = library_stats(lib)
    n1, n2 = d.n_bases, 3 * d.samples
    assert stats["dictionary_bytes"] == 8 * n1 * n2             # n1 x n2 numbers
    assert stats["skills_bytes"] == sum(s.payload_bytes for s in skills)
    assert stats["raw_bytes"] == 12 * sum(s.n_samples for s in skills)
    assert stats["ratio"] == pytest.approx(stats["raw_bytes"] / stats["library_bytes"])
    # each further skill adds only its codes: the library grows slower than the raw data
    assert stats["per_skill"][2]["bytes"] < stats["per_skill"][2]["raw_bytes"] / 3
