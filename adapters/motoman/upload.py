"""Sending INFORM jobs to a controller over FTP (issue 6, requirement 10).

``--upload ftp://[USER[:PASSWORD]@]HOST[:PORT]/PATH`` stores each job in
PATH (for example ``JOB``) as ASCII, deleting an older file of the same name
first, the way DX-series controllers expect it (shared/reference/inform-jbi.md
section 5; whether an NX100 has FTP is not confirmed). Without a user the
login is ``ftp`` with an empty password.
"""

from __future__ import annotations

import ftplib
import socket
from pathlib import Path
from urllib.parse import unquote, urlsplit

from stx.core.errors import InputError, StxError

DEFAULT_USER = "ftp"
TIMEOUT_S = 10.0


class UploadError(StxError):
    """The FTP server refused a login, a folder or a file."""


def parse_ftp_url(url: str) -> dict:
    """``{"host", "port", "user", "password", "folder"}`` from an ftp:// URL."""
    try:
        parts = urlsplit(url)
    except ValueError as exc:  # an unclosed [ of an IPv6 host
        raise InputError(f"{url!r} is not an ftp://HOST/PATH address ({exc})",
                         source="--upload") from None
    if parts.scheme.lower() != "ftp" or not parts.hostname:
        raise InputError(f"{url!r} is not an ftp://HOST/PATH address", source="--upload")
    try:
        port = parts.port
    except ValueError:
        port = 0
    if port is not None and not 1 <= port <= 65535:
        raise InputError(f"{url!r} has a bad port (1..65535)", source="--upload")
    port = port or 21
    return {"host": parts.hostname, "port": port,
            "user": unquote(parts.username) if parts.username else DEFAULT_USER,
            "password": unquote(parts.password) if parts.password else "",
            "folder": unquote(parts.path.lstrip("/"))}


def upload_jobs(files, url: str, timeout: float = TIMEOUT_S) -> list:
    """Store ``files`` (paths of .JBI jobs) on the FTP server at ``url``.

    Returns the remote names stored, in order. Raises UploadError when the
    server refuses, InputError for a bad URL or a missing file.
    """
    target = parse_ftp_url(url)
    files = [Path(f) for f in files]
    for f in files:
        if not f.is_file():
            raise InputError("no such job file to upload", source=f)
    stored = []
    try:
        with ftplib.FTP(timeout=timeout) as ftp:
            ftp.connect(target["host"], target["port"])
            ftp.login(target["user"], target["password"])
            if target["folder"]:
                ftp.cwd(target["folder"])
            for f in files:
                try:
                    ftp.delete(f.name)
                except ftplib.error_perm:
                    pass            # nothing to replace
                with open(f, "rb") as handle:
                    ftp.storlines(f"STOR {f.name}", handle)
                stored.append(f.name)
    except ftplib.all_errors as exc:
        done = f" after storing {', '.join(stored)}" if stored else ""
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc).strip()
        if isinstance(exc, socket.timeout):
            reason = "timed out"
        raise UploadError(f"upload to {target['host']}:{target['port']} failed{done}: "
                          f"{reason}") from None
    return stored
