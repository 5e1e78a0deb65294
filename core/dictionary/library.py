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

import shutil
from pathlib import Path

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


def add_to_library(directory, skill_path, dictionary: MotionDictionary) -> Path:
    """Copy a skill into the library; the first skill brings its dictionary.

    A skill coded with another dictionary than the library's is refused.
    Returns the skill's path in the library.
    """
    directory = Path(directory)
    skill = read_skill(skill_path)
    if skill.dictionary_id != dictionary.id:
        raise InputError(f"skill was coded with dictionary {skill.dictionary_id}, not "
                         f"{dictionary.id}", source=skill_path)
    directory.mkdir(parents=True, exist_ok=True)
    own = directory / LIBRARY_DICTIONARY
    if own.is_file():
        existing = MotionDictionary.load(own)
        if existing.id != skill.dictionary_id:
            raise InputError(f"skill was coded with dictionary {skill.dictionary_id}, but the "
                             f"library {directory} holds dictionary {existing.id}; a library "
                             "has one dictionary", source=skill_path)
    else:
        dictionary.save(own)
    target = directory / Path(skill_path).name
    if Path(skill_path).resolve() != target.resolve():
        shutil.copyfile(skill_path, target)
    return target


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
