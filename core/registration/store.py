"""The on-disk cache of platform registrations.

Registrations live under ``$STX_HOME/registrations/`` (default: the per-user
cache directory, ``$XDG_CACHE_HOME/stx`` or ``~/.cache/stx``), one JSON file
per registration named by its key: a content hash of both platforms'
``definition()``, the matched motions and the settings. A platform whose
definition changes (another tool length, other limits) has another key, so
its registration is computed afresh; the old file stays for the old model.
Files are written atomically.
"""

from __future__ import annotations

import json
import os
import warnings
from pathlib import Path

from ..atomic import write_text_atomic
from ..hashing import content_hash
from .platforms import PairRegistration

HOME_ENV = "STX_HOME"
FORMAT = "stx-registration/2"  # 2: with the tool-frame offset
FORMAT_PREFIX = "stx-registration/"


def default_home() -> Path:
    """``$STX_HOME``, else ``$XDG_CACHE_HOME/stx``, else ``~/.cache/stx``."""
    if os.environ.get(HOME_ENV):
        return Path(os.environ[HOME_ENV]).expanduser()
    cache = os.environ.get("XDG_CACHE_HOME")
    return (Path(cache).expanduser() if cache else Path.home() / ".cache") / "stx"


class StoreWarning(UserWarning):
    """A cached registration file could not be read; it is ignored (and recomputed)."""


class RegistrationStore:
    """Registrations on disk, keyed by :func:`~.platforms.pair_key`.

    Parameters
    ----------
    home : path, optional
        The stx home directory (default :func:`default_home`); files go to
        ``home/registrations``.
    """

    def __init__(self, home=None):
        self.home = Path(home).expanduser() if home is not None else default_home()
        self.folder = self.home / "registrations"

    def path(self, key: str, source: str = "", target: str = "") -> Path:
        prefix = f"{source}-{target}-" if source and target else ""
        return self.folder / f"{prefix}{key}.json"

    def get(self, key: str) -> PairRegistration | None:
        """The registration stored under ``key``, or None (also for an unreadable file)."""
        for file in sorted(self.folder.glob(f"*{key}.json")) if self.folder.is_dir() else ():
            registration = self._read(file)
            if registration is not None and registration.key == key:
                return registration
        return None

    def put(self, registration: PairRegistration, source_definition: dict | None = None,
            target_definition: dict | None = None) -> Path:
        """Write ``registration`` (atomically); returns the file."""
        data = {"format": FORMAT, **registration.to_dict()}
        if source_definition is not None:
            data["source_definition_hash"] = content_hash(source_definition)
        if target_definition is not None:
            data["target_definition_hash"] = content_hash(target_definition)
        file = self.path(registration.key, registration.source, registration.target)
        write_text_atomic(file, json.dumps(data, indent=1, sort_keys=True) + "\n")
        return file

    def entries(self) -> list:
        """Every readable stored registration, with its definition hashes:
        a list of (PairRegistration, source_hash, target_hash)."""
        out = []
        if not self.folder.is_dir():
            return out
        for file in sorted(self.folder.glob("*.json")):
            data = self._load(file)
            registration = self._read(file, data)
            if registration is not None:
                out.append((registration, data.get("source_definition_hash"),
                            data.get("target_definition_hash")))
        return out

    def _load(self, file: Path):
        try:
            return json.loads(file.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None

    def _read(self, file: Path, data=None):
        data = self._load(file) if data is None else data
        if isinstance(data, dict) and str(data.get("format", "")).startswith(FORMAT_PREFIX) \
                and data["format"] != FORMAT:
            return None  # an older stx's entry: its key differs, it is recomputed, not an error
        try:
            if not isinstance(data, dict) or data.get("format") != FORMAT:
                raise ValueError("not an stx registration file")
            return PairRegistration.from_dict(data)
        except (KeyError, TypeError, ValueError) as exc:
            warnings.warn(f"{file}: ignoring an unreadable cached registration ({exc})",
                          StoreWarning, stacklevel=3)
            return None
