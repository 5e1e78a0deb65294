"""Where dictionaries live on disk, and learning one only when it is missing.

Dictionaries are stored under ``$STX_HOME/dictionaries`` (default: the
per-user cache, ``$XDG_CACHE_HOME/stx`` or ``~/.cache/stx``) or a directory
given explicitly (``--store DIR``). A file is named after its platform and a
key: the content hash of the platform's definition together with every
learning parameter, so a changed robot model or a changed parameter gets a
dictionary of its own, and the same request finds the same file again.
Files are written atomically (:mod:`stx.core.atomic`).
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

from ..errors import InputError
from ..hashing import content_hash
from ..potential import sampling_key
from .learning import learn_dictionary, learning_params
from .model import VERSION, MotionDictionary

SUBDIR = "dictionaries"
#: name of the dictionary file inside a skill library directory
LIBRARY_DICTIONARY = "dictionary.npz"


def default_store() -> Path:
    """``$STX_HOME``, else ``$XDG_CACHE_HOME/stx``, else ``~/.cache/stx``."""
    home = os.environ.get("STX_HOME")
    if home:
        return Path(home).expanduser()
    cache = os.environ.get("XDG_CACHE_HOME")
    return (Path(cache).expanduser() if cache else Path.home() / ".cache") / "stx"


def dictionary_dir(store=None) -> Path:
    """The folder holding dictionary files of ``store`` (a store root; None: the default)."""
    return Path(store if store is not None else default_store()).expanduser() / SUBDIR


def dictionary_key(platform, params: dict) -> str:
    """Content hash of the platform definition and the learning parameters."""
    return content_hash({"platform": platform.definition(), "params": params,
                         "version": VERSION, **sampling_key(platform.limits)})


def dictionary_path(platform, params: dict, store=None) -> Path:
    """Where the dictionary of ``platform`` learned with ``params`` is (or would be) stored."""
    return dictionary_dir(store) / f"{platform.name}-{dictionary_key(platform, params)}.npz"


def load_or_learn(platform, store=None, n_trajectories: int = 10000, n_bases: int = 25,
                  seed: int = 0, progress=None, **params) -> MotionDictionary:
    """The platform's dictionary: loaded from the store, else learned and saved there.

    Parameters
    ----------
    platform : Skeleton
        Its ``definition()`` keys the file; its potential trajectories teach it.
    store : path-like, optional
        Store root (default :func:`default_store`).
    n_trajectories, n_bases, seed :
        Potential trajectories, bases K, random seed.
    progress : callable, optional
        ``progress(done, total)`` while learning.
    **params
        Other learning parameters (:data:`~.learning.LEARN_DEFAULTS`).

    A stored file that cannot be read (corrupt, cut short) is warned about in
    one line naming it, then learned again and overwritten.
    """
    if not hasattr(platform, "definition") or not hasattr(platform, "potential_trajectories"):
        raise InputError(f"load_or_learn needs a platform instance (registry.platform(NAME)), "
                         f"got {platform!r}")
    params = learning_params(n_trajectories=n_trajectories, n_bases=n_bases, seed=seed, **params)
    path = dictionary_path(platform, params, store)
    if path.is_file():
        try:
            return MotionDictionary.load(path)
        except InputError as exc:
            warnings.warn(f"{path}: ignoring an unreadable cached dictionary ({exc.reason}); "
                          "recomputing it", UserWarning, stacklevel=2)
    dictionary = learn_dictionary(platform, progress=progress, **params)
    dictionary.save(path)
    return dictionary


def find_dictionary(dictionary_id: str, store=None, also=(),
                    advice: str = "pass --dictionary FILE",
                    platform: str = "NAME") -> MotionDictionary:
    """The dictionary with id ``dictionary_id`` from ``also`` (files or folders) or the store.

    Raises InputError naming where it looked when it is not found (and the files
    there that are damaged, since the one wanted may be among them), and what else
    to do: learn it for ``platform``, or ``advice``.
    """
    named = []
    for item in [also] if isinstance(also, (str, os.PathLike)) else also:
        item = Path(item)
        named.append(item / LIBRARY_DICTIONARY if item.is_dir() else item)
    folder = dictionary_dir(store)
    places = named + (sorted(folder.glob("*.npz")) if folder.is_dir() else [])
    damaged = []
    for candidate in places:
        if not candidate.is_file():
            continue
        try:
            dictionary = MotionDictionary.load(candidate)
        except InputError as exc:  # the id is in the file, so a damaged one may be it
            damaged.append(f"; {candidate} is damaged ({exc.reason})")
            continue
        if dictionary.id == dictionary_id:
            return dictionary
    where = ", ".join(str(Path(p)) for p in [*also, folder])
    raise InputError(f"dictionary {dictionary_id} was not found (looked in {where}"
                     f"{''.join(damaged)}); learn it with 'stx learn --platform {platform}' "
                     f"using the same parameters, or {advice}")
