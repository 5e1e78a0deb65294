import pytest

from stx.core.atomic import atomic_writer, write_text_atomic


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
