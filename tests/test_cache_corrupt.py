"""A corrupt cached dictionary is warned about (naming the file), learned again and
overwritten, as a corrupt cached registration is; it is not a hard error."""

import json
import warnings

import numpy as np
import pytest
from clihelpers import run_json
from dictionary_helpers import SMALL

from stx.adapters.motoman import MotomanHP3JC
from stx.core.dictionary.learning import learning_params
from stx.core.dictionary.model import MotionDictionary
from stx.core.dictionary.store import dictionary_path, load_or_learn

ROBOT = MotomanHP3JC()


@pytest.mark.parametrize("corrupt", [lambda data: b"garbage bytes, not a zip file",
                                     lambda data: data[: len(data) // 2]],
                         ids=["garbage", "cut short"])
def test_a_corrupt_cached_dictionary_is_warned_about_and_learned_again(tmp_path, corrupt):
    first = load_or_learn(ROBOT, tmp_path, **SMALL)
    path = dictionary_path(ROBOT, learning_params(**SMALL), tmp_path)
    path.write_bytes(corrupt(path.read_bytes()))
    calls = []
    with pytest.warns(UserWarning) as record:
        again = load_or_learn(ROBOT, tmp_path, progress=lambda done, total: calls.append(done),
                              **SMALL)
    # one warning: the file is closed too (np.load left a cut-short zip open, a ResourceWarning)
    (message,) = [str(w.message) for w in record]
    assert message.startswith(f"{path}: ignoring an unreadable cached dictionary (")
    assert message.endswith("; recomputing it") and "\n" not in message
    assert calls                                            # learned, not loaded
    assert again.id == first.id
    np.testing.assert_array_equal(again.components, first.components)
    assert MotionDictionary.load(path).id == first.id       # overwritten with a good file
    assert [p.name for p in path.parent.iterdir()] == [path.name]      # no temporary left
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert load_or_learn(ROBOT, tmp_path, **SMALL).id == first.id


def test_stx_learn_over_a_corrupt_cached_dictionary_recomputes_it(tmp_path):
    args = ("learn", "--platform", "motoman", "--trajectories", "50", "--store", tmp_path)
    first = run_json(*args)
    path = tmp_path / "dictionaries" / first["path"].rsplit("/", 1)[-1]
    path.write_bytes(b"\x00" * 64)
    with pytest.warns(UserWarning, match=f"{path}: ignoring an unreadable cached dictionary"):
        again = run_json(*args)
    assert again["dictionary_id"] == first["dictionary_id"]
    assert (first["learned"], again["learned"], run_json(*args)["learned"]) == (True, True, False)
    assert MotionDictionary.load(path).id == first["dictionary_id"]


def test_the_command_line_prints_the_warning_on_one_line(tmp_path):
    """Python's own format would add a second line, the source line that warned."""
    import subprocess
    import sys

    args = [sys.executable, "-m", "stx.cli", "learn", "--platform", "motoman",
            "--trajectories", "50", "--store", str(tmp_path), "--json"]
    first = json.loads(subprocess.run(args, capture_output=True, text=True, check=True).stdout)
    path = tmp_path / "dictionaries" / first["path"].rsplit("/", 1)[-1]
    path.write_bytes(b"\x00" * 64)
    done = subprocess.run(args, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    warned = [line for line in done.stderr.splitlines() if line.startswith("Warning: ")]
    assert len(warned) == 1, done.stderr
    assert warned[0].startswith(f"Warning: {path}: ignoring an unreadable cached dictionary (")
    assert warned[0].endswith("); recomputing it")
    assert "warnings.warn" not in done.stderr and "store.py" not in done.stderr
