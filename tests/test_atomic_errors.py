"""A failed write (a full disk) names the destination and leaves neither it nor a temporary."""

import errno
import os

import pytest

from clihelpers import assert_one_line_error, run
from stx.core.atomic import (atomic_writer, write_bytes_atomic, write_files_atomic,
                             write_text_atomic)


def disk_full(*args):
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


@pytest.fixture
def full_disk(monkeypatch):
    """Every fsync fails as on a full disk (the data never reaches it)."""
    monkeypatch.setattr(os, "fsync", disk_full)


WRITERS = {
    "text": lambda path: write_text_atomic(path, "data\r\n", newline=""),
    "bytes": lambda path: write_bytes_atomic(path, b"data"),
    "several": lambda path: write_files_atomic({path: "m", path.with_name("PART.JBI"): "p"}),
}


@pytest.mark.parametrize("writer", list(WRITERS))
def test_a_failed_fsync_names_the_destination_and_leaves_nothing(tmp_path, full_disk, writer):
    target = tmp_path / "OUT.JBI"
    with pytest.raises(OSError) as err:
        WRITERS[writer](target)
    assert (err.value.errno, err.value.filename) == (errno.ENOSPC, str(target))
    assert list(tmp_path.iterdir()) == []


def test_a_failed_write_in_the_block_names_the_destination_and_keeps_the_old_file(tmp_path):
    target = tmp_path / "OUT.csv"
    target.write_text("old")
    with pytest.raises(OSError) as err:
        with atomic_writer(target) as handle:
            handle.write("half")
            disk_full()
    assert (err.value.errno, err.value.filename) == (errno.ENOSPC, str(target))
    assert [p.name for p in tmp_path.iterdir()] == ["OUT.csv"]
    assert target.read_text() == "old"


def test_an_error_about_another_file_in_the_block_is_left_as_it_is(tmp_path):
    target = tmp_path / "OUT.csv"
    with pytest.raises(FileNotFoundError) as err:
        with atomic_writer(target):
            open(tmp_path / "missing.txt")
    assert err.value.filename == str(tmp_path / "missing.txt")
    assert list(tmp_path.iterdir()) == []


def test_stx_export_on_a_full_disk_is_one_line_naming_the_output(shared_data, tmp_path,
                                                                  full_disk):
    out = tmp_path / "arm.csv"
    result = run("export", shared_data / "cmu" / "13_17.amc", "-o", out)
    assert_one_line_error(result, 2, f"Error: {out}: No space left on device")
    assert list(tmp_path.iterdir()) == []
