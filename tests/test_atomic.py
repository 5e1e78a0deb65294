import errno
import os
import stat

import pytest

from stx.core.atomic import atomic_writer, write_files_atomic, write_text_atomic


def test_replaces_on_success_and_leaves_nothing_on_failure(tmp_path):
    target = tmp_path / "out" / "JOB.JBI"
    write_text_atomic(target, "first\r\n", newline="")
    assert target.read_bytes() == b"first\r\n"
    with pytest.raises(RuntimeError):
        with atomic_writer(target) as f:
            f.write("half")
            raise RuntimeError("writer failed")
    assert target.read_bytes() == b"first\r\n"
    assert [p.name for p in target.parent.iterdir()] == ["JOB.JBI"]


def test_an_abandoned_write_takes_away_the_folders_it_made_and_only_those(tmp_path):
    """Interrupted (Ctrl-C) or failed, a write into folders that did not exist leaves none
    of them; a folder that existed before stays, and so does one something else filled."""
    kept = tmp_path / "kept"
    kept.mkdir()
    for exc in (KeyboardInterrupt, RuntimeError):
        with pytest.raises(exc):
            with atomic_writer(kept / "a" / "b" / "X.csv") as f:
                f.write("half")
                raise exc()
        assert list(kept.iterdir()) == []
    (kept / "C.JBI").mkdir()               # the third file cannot be renamed into place
    with pytest.raises(IsADirectoryError):
        write_files_atomic({kept / "m" / "A.JBI": "a", kept / "n" / "o" / "B.JBI": "b",
                            kept / "C.JBI": "c"}, newline="")
    assert sorted(p.name for p in kept.iterdir()) == ["C.JBI"]
    other = kept / "p"
    with pytest.raises(RuntimeError):
        with atomic_writer(other / "q" / "X.csv") as f:
            (other / "left.txt").write_text("not ours")
            raise RuntimeError()
    assert sorted(p.name for p in other.iterdir()) == ["left.txt"]


def test_error_names_the_destination_not_the_temporary(tmp_path):
    (tmp_path / "JOB.JBI").mkdir()            # a directory where the file goes
    with pytest.raises(IsADirectoryError) as err:
        write_text_atomic(tmp_path / "JOB.JBI", "x")
    assert err.value.filename == str(tmp_path / "JOB.JBI")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["JOB.JBI"]


def test_files_are_written_all_or_nothing(tmp_path):
    (tmp_path / "C.JBI").mkdir()              # the third file cannot be renamed into place
    files = {tmp_path / name: f"{name}\r\n" for name in ("A.JBI", "B.JBI", "C.JBI", "D.JBI")}
    with pytest.raises(IsADirectoryError) as err:
        write_files_atomic(files, newline="")
    assert err.value.filename == str(tmp_path / "C.JBI")
    # neither the files renamed before the failure nor any temporary are left
    assert sorted(p.name for p in tmp_path.iterdir()) == ["C.JBI"]
    assert write_files_atomic({tmp_path / "A.JBI": "a", tmp_path / "B.JBI": b"b"}) == [
        tmp_path / "A.JBI", tmp_path / "B.JBI"]
    assert (tmp_path / "A.JBI").read_text() == "a" and (tmp_path / "B.JBI").read_bytes() == b"b"


def test_files_that_existed_are_restored_after_a_failure(tmp_path, monkeypatch):
    old = {"A.JBI": b"old a", "B.JBI": b"old b"}
    for name, data in old.items():
        (tmp_path / name).write_bytes(data)
    replace = os.replace
    calls = []

    def failing_third(src, dst):
        calls.append(dst)
        if len(calls) == 3:
            raise OSError(errno.ENOSPC, "No space left on device", src)
        replace(src, dst)

    monkeypatch.setattr(os, "replace", failing_third)
    files = {tmp_path / "A.JBI": "new a", tmp_path / "N.JBI": "new", tmp_path / "B.JBI": "new b"}
    with pytest.raises(OSError, match="No space") as err:
        write_files_atomic(files)
    assert err.value.filename == str(tmp_path / "B.JBI")
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == old


def test_a_new_file_gets_the_umask_s_permissions_and_a_replaced_one_keeps_its_own(tmp_path):
    """Not mkstemp's 0600: a job another account (the cell's FTP server) must read."""
    old = os.umask(0o022)
    try:
        new = write_text_atomic(tmp_path / "NEW.JBI", "x")
        both = write_files_atomic({tmp_path / "A.JBI": "a", tmp_path / "B.JBI": b"b"})
    finally:
        os.umask(old)
    for path in (new, *both):
        assert stat.S_IMODE(path.stat().st_mode) == 0o644
    kept = tmp_path / "KEPT.JBI"
    kept.write_text("old")
    kept.chmod(0o640)
    write_text_atomic(kept, "new")
    write_files_atomic({kept: "newer"})
    assert stat.S_IMODE(kept.stat().st_mode) == 0o640 and kept.read_text() == "newer"
