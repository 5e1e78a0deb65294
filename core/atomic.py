"""Atomic file output: a reader never sees a half-written file.

* :func:`atomic_writer`, :func:`write_text_atomic`, :func:`write_bytes_atomic`:
  one file, written to a temporary beside it and renamed into place.
* :func:`write_files_atomic`: several files that belong together (a main
  job and the parts it calls) are written all-or-nothing.

Errors name the destination file, never the temporary: an OSError while
the output is written, flushed, synced or renamed (a full disk, say) is
raised again with the destination as its ``filename``, which the command
line prints as ``Error: <destination>: <reason>``.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from pathlib import Path


def _temporary(path: Path, tag: str = "tmp") -> tuple:
    """``(fd, name)`` of a new temporary file beside ``path``, with the permissions
    ``path`` will have: an existing file's, else a new file's under the umask
    (mkstemp's own 0600 would leave the output unreadable to the robot cell's
    other accounts, such as an FTP server's)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        fd, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=f".{tag}", dir=path.parent)
    except OSError as exc:
        raise _naming(exc, path) from exc
    try:
        mode = path.stat().st_mode & 0o7777
    except OSError:
        mode = 0o666 & ~_umask()
    try:
        os.fchmod(fd, mode)
    except OSError as exc:
        os.close(fd)
        _unlink(name)
        raise _naming(exc, path) from exc
    return fd, name


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _naming(exc: OSError, path: Path) -> OSError:
    """``exc`` re-made to name ``path`` (the destination) instead of a temporary."""
    try:
        return type(exc)(exc.errno, exc.strerror or str(exc), str(path))
    except TypeError:        # an OSError subclass with its own constructor
        return OSError(exc.errno, exc.strerror or str(exc), str(path))


def _missing_folders(folder: Path) -> list:
    """The folders of ``folder``'s path that do not exist yet, innermost first: what writing
    into it will make, and an abandoned write takes away again (:func:`_remove_made`)."""
    missing = []
    for candidate in (folder, *folder.parents):
        if candidate.exists():
            break
        missing.append(candidate)
    return missing


def _remove_made(folders) -> None:
    """Remove ``folders`` (innermost first) that are empty."""
    for folder in folders:
        with contextlib.suppress(OSError):
            folder.rmdir()


def _unlink(name) -> None:
    with contextlib.suppress(OSError):
        os.unlink(name)


@contextlib.contextmanager
def atomic_writer(path, mode: str = "w", newline: str | None = None, encoding: str | None = "ascii"):
    """Open a temporary file beside ``path``; on success it replaces ``path``.

    On an exception the temporary file is removed, and the folders made for it, and
    ``path`` is untouched.
    An OSError that names no file or the temporary (a failed write, flush,
    fsync or rename) is raised naming ``path``; one naming another file (raised
    by the caller's code in the ``with`` block) is raised unchanged.
    ``mode`` is ``"w"`` (text, ``encoding``) or ``"wb"``.
    """
    path = Path(path)
    made = _missing_folders(path.parent)
    try:
        fd, tmp = _temporary(path)
    except BaseException:
        _remove_made(made)
        raise
    try:
        try:
            if "b" in mode:
                handle = os.fdopen(fd, mode)
            else:
                handle = os.fdopen(fd, mode, newline=newline, encoding=encoding)
            with handle:
                yield handle
                handle.flush()
                os.fsync(handle.fileno())
            os.replace(tmp, path)
        except OSError as exc:
            if exc.filename not in (None, tmp):
                raise
            raise _naming(exc, path) from exc
    except BaseException:
        _unlink(tmp)
        _remove_made(made)
        raise


def write_text_atomic(path, text: str, newline: str | None = None, encoding: str = "ascii") -> Path:
    """Write ``text`` to ``path`` atomically; returns the path."""
    with atomic_writer(path, "w", newline=newline, encoding=encoding) as f:
        f.write(text)
    return Path(path)


def write_bytes_atomic(path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically; returns the path."""
    with atomic_writer(path, "wb") as f:
        f.write(data)
    return Path(path)


def _backup(path: Path):
    """A temporary hard link (or copy) of the existing file ``path``; None if there is none."""
    if not path.is_file():
        return None
    fd, name = _temporary(path, "old")
    os.close(fd)
    _unlink(name)
    try:
        os.link(path, name, follow_symlinks=False)
    except OSError:
        try:
            shutil.copy2(path, name, follow_symlinks=False)
        except OSError as exc:
            _unlink(name)
            raise _naming(exc, path) from exc
    return name


def write_files_atomic(files, newline: str | None = None, encoding: str = "ascii") -> list:
    """Write several files all-or-nothing; returns their paths, in order.

    ``files`` maps each path to its text (``str``) or ``bytes``. Every file
    is first written to a temporary beside it; only when all are written are
    they renamed into place, in the order given (put the file that refers to
    the others last). If anything fails, the temporaries are removed, every
    file renamed in this call is taken away again, and a file that existed
    before the call is put back as it was (from a hard link, or a copy, taken
    just before it was replaced). The error names the destination file. Only
    a crash of the process itself during the renames can leave a mixture of
    old and new files (and temporaries) behind.
    """
    items = [(Path(path), data) for path, data in dict(files).items()]
    made = sorted({f for path, _ in items for f in _missing_folders(path.parent)},
                  key=lambda f: -len(f.parts))        # innermost first
    temps, backups, renamed = {}, {}, []
    try:
        for path, data in items:
            fd, temps[path] = _temporary(path)
            try:
                if isinstance(data, bytes):
                    handle = os.fdopen(fd, "wb")
                else:
                    handle = os.fdopen(fd, "w", newline=newline, encoding=encoding)
                with handle:
                    handle.write(data)
                    handle.flush()
                    os.fsync(handle.fileno())
            except OSError as exc:
                raise _naming(exc, path) from exc
        for path, _ in items:
            backups[path] = _backup(path)
            try:
                os.replace(temps[path], path)
            except OSError as exc:
                raise _naming(exc, path) from exc
            renamed.append(path)
    except BaseException:
        for path in reversed(renamed):
            if backups.get(path):
                with contextlib.suppress(OSError):    # if this fails, the old file stays as .old
                    os.replace(backups.pop(path), path)
            else:
                _unlink(path)
        for name in [*temps.values(), *backups.values()]:
            if name:
                _unlink(name)
        _remove_made(made)
        raise
    for name in backups.values():
        if name:
            _unlink(name)
    return [path for path, _ in items]
