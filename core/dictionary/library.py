"""A skill library: one directory, one dictionary, many skills (thesis 5.5).

Layout: ``DIR/dictionary.npz`` (the dictionary every skill was coded with)
and ``DIR/*.stx`` (the skills). The thesis compares the library's size,
``n1 x n2 + n1 x N`` (n1 bases of n2 frames, and n1 weights for each of N
skills), against storing every skill's trajectory, ``n2 x N``. Here bases are
windows of ``samples`` points and a skill stores sparse weights per window,
so the same comparison is made in bytes: the dictionary's bases (float64)
plus the skills' stored numbers, against the raw trajectories as float32
x, y, z per sample (the rate-distortion benchmark's 1x reference).
"""

from __future__ import annotations

import contextlib
from pathlib import Path

from ..atomic import write_files_atomic
from ..errors import InputError
from .model import MotionDictionary
from .skillfile import read_skill
from .store import LIBRARY_DICTIONARY

RAW_BYTES_PER_SAMPLE = 12  # float32 x, y, z


def library_dictionary(directory) -> MotionDictionary:
    """The library's dictionary; InputError when the directory has none."""
    path = Path(directory) / LIBRARY_DICTIONARY
    if not Path(directory).is_dir():
        raise InputError("is not a directory", source=directory)
    if not path.is_file():
        raise InputError(f"the library has no {LIBRARY_DICTIONARY} (add a skill with "
                         "'stx library add DIR SKILL.stx' to create it)", source=directory)
    return MotionDictionary.load(path)


def add_to_library(directory, skill_path, dictionary: MotionDictionary, replace=False) -> Path:
    """Copy one skill into the library (see :func:`add_skills`); returns its path there."""
    return add_skills(directory, [skill_path], dictionary=dictionary, replace=replace)[0][0]


def add_skills(directory, skill_paths, dictionary: MotionDictionary | None = None,
               find=None, replace: bool = False) -> list:
    """Copy skills into the library, all or nothing; the first brings its dictionary.

    Every skill is read and checked before anything is written: it must have
    been coded with ``dictionary`` (when given), with the library's own
    dictionary (when it has one), and with the same dictionary as the other
    skills. When the library has no dictionary yet, it is ``dictionary`` or
    ``find(dictionary_id, skill_path)``. A skill lands as ``DIR/NAME.stx``
    (``NAME`` is its file name without the suffix, so ``library stats``,
    which reads ``*.stx``, counts it). Two inputs landing on the same name are
    refused unless their bytes are the same; a library skill of that name is
    left alone when it is identical, and replaced only with ``replace``.
    The dictionary and the skills are then written with
    :func:`~stx.core.atomic.write_files_atomic`.

    Returns ``(path in the library, action)`` per input, action being
    ``"added"``, ``"replaced"`` or ``"unchanged"``.
    """
    directory = Path(directory)
    if directory.exists() and not directory.is_dir():
        raise InputError("is not a directory", source=directory)
    own_path = directory / LIBRARY_DICTIONARY
    own = MotionDictionary.load(own_path) if own_path.is_file() else None
    skills = [(Path(p), read_skill(p)) for p in skill_paths]
    first_path, first = skills[0]
    for path, skill in skills:
        if dictionary is not None and skill.dictionary_id != dictionary.id:
            raise InputError(f"skill was coded with dictionary {skill.dictionary_id}, not "
                             f"{dictionary.id}", source=path)
        if own is not None and skill.dictionary_id != own.id:
            raise InputError(f"skill was coded with dictionary {skill.dictionary_id}, but the "
                             f"library {directory} holds dictionary {own.id}; a library "
                             "has one dictionary", source=path)
        if skill.dictionary_id != first.dictionary_id:
            raise InputError(f"skill was coded with dictionary {skill.dictionary_id}, but "
                             f"{first_path} with {first.dictionary_id}; a library has one "
                             "dictionary", source=path)
    files = {}
    if own is None:
        new = dictionary if dictionary is not None else find(first.dictionary_id, first_path)
        files[own_path] = new.to_bytes()
    results, sources = [], {}
    for path, _ in skills:
        target = directory / Path(path.name).with_suffix(".stx")
        data = path.read_bytes()
        if target in sources:
            if sources[target][1] != data:
                raise InputError(f"{sources[target][0]} and {path} would both be added as "
                                 f"{target.name}; rename one", source=directory)
            results.append((target, "unchanged"))
            continue
        sources[target] = (path, data)
        action = "added"
        if target.exists() or target.is_symlink():
            if not target.is_file():
                raise InputError("is in the way of a skill and is not a file", source=target)
            if target.read_bytes() == data:
                results.append((target, "unchanged"))
                continue
            if not replace:
                raise InputError(f"the library already holds a different skill {target.name} "
                                 f"(give --replace to replace it with {path})", source=directory)
            action = "replaced"
        files[target] = data
        results.append((target, action))
    made = not directory.exists()
    directory.mkdir(parents=True, exist_ok=True)
    try:
        write_files_atomic(files)
    except BaseException:
        if made:
            with contextlib.suppress(OSError):  # only if it is still empty
                directory.rmdir()
        raise
    return results


def library_stats(directory) -> dict:
    """Sizes of the library against raw trajectories, in bytes.

    Returns a JSON-ready dict: ``dictionary_id``, ``n_bases`` (n1),
    ``basis_samples``, ``skills`` (N), ``frames`` (sum of n2 over skills),
    ``dictionary_bytes`` (bases as float64), ``dictionary_file_bytes``,
    ``skills_bytes`` (stored numbers), ``skills_file_bytes``,
    ``library_bytes`` (dictionary + skills), ``raw_bytes`` (float32 xyz per
    frame), ``ratio`` (raw / library), and ``per_skill`` rows.
    """
    directory = Path(directory)
    dictionary = library_dictionary(directory)
    rows = []
    for path in sorted(directory.glob("*.stx")):
        skill = read_skill(path)
        if skill.dictionary_id != dictionary.id:
            raise InputError(f"skill was coded with dictionary {skill.dictionary_id}, but the "
                             f"library holds dictionary {dictionary.id}", source=path)
        rows.append({"skill": path.name, "frames": skill.n_samples, "duration": skill.duration,
                     "windows": skill.n_windows, "nnz": skill.nnz,
                     "bytes": skill.payload_bytes, "file_bytes": path.stat().st_size,
                     "raw_bytes": RAW_BYTES_PER_SAMPLE * skill.n_samples,
                     "rmse": skill.stats.get("rmse")})
    skills_bytes = sum(r["bytes"] for r in rows)
    raw = sum(r["raw_bytes"] for r in rows)
    library = dictionary.nbytes + skills_bytes
    return {
        "directory": str(directory), "dictionary_id": dictionary.id,
        "platform": dictionary.platform, "n_bases": dictionary.n_bases,
        "basis_samples": dictionary.samples, "skills": len(rows),
        "frames": sum(r["frames"] for r in rows),
        "dictionary_bytes": dictionary.nbytes,
        "dictionary_file_bytes": (directory / LIBRARY_DICTIONARY).stat().st_size,
        "skills_bytes": skills_bytes, "skills_file_bytes": sum(r["file_bytes"] for r in rows),
        "library_bytes": library, "raw_bytes": raw,
        "ratio": raw / library if library else None,
        "per_skill": rows,
    }
