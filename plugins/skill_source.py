"""Skill files (``.stx``, what ``stx encode`` writes) as transfer sources.

A skill is its codes: the transfer decodes them (towards a new goal) with the
dictionary they were coded with, rather than coding the decoded path again
(:class:`~stx.core.recording.Recording` ``coded``).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from stx.core.errors import InputError, StxError
from stx.core.path import CartesianPath
from stx.core.recording import Recording

from .transfer_checks import LONGEST_SOURCE, transferable

#: A skill whose reconstruction RMS (metres, as stx encode measured it) is above this is
#: warned about when it is a source: ten times the default coding tolerance.
COARSE_SKILL = 0.01
#: A skill file's samples per second at most (a robot program read at 1 kHz has 1,000):
#: its path is decoded at its own time stamps, and nothing else bounds their number.
MAX_SOURCE_RATE = 2000.0


def is_skill_file(clip) -> bool:
    """Whether ``clip`` is a skill file: as stx writes one, or any zip named ``.stx`` (so
    that a damaged or re-packed skill gets the skill reader's own error)."""
    from stx.core.dictionary.skillfile import looks_like_skill

    with open(clip, "rb") as handle:
        head = handle.read(64)
    return looks_like_skill(head) or (head[:2] == b"PK" and Path(clip).suffix.lower() == ".stx")


def load_skill(registry, store, clip: Path, platform, model, options,
               dictionary=None) -> Recording:
    """A skill file as a recording: its path decoded at its own time stamps,
    with its codes and their dictionary (``dictionary`` if given, else the one
    beside it, as in a library, or in the store) as ``coded``."""
    from stx.core.dictionary.skill import decode_skill
    from stx.core.dictionary.skillfile import read_skill
    from stx.core.dictionary.store import find_dictionary

    asf = options.pop("asf", None)
    used = [key for key, value in options.items() if value is not None and value is not False]
    if used:
        raise InputError(f"a skill file is already coded: --{used[0]} does not apply",
                         source=clip)
    skill = read_skill(clip)
    if skill.duration > LONGEST_SOURCE:  # before decoding it: that is its size
        raise InputError(f"the skill lasts {skill.duration:.0f} s; stx transfers at most "
                         f"{LONGEST_SOURCE:.0f} s (an hour) at once", source=clip)
    if skill.n_samples > LONGEST_SOURCE * MAX_SOURCE_RATE:
        raise InputError(f"the skill has {skill.n_samples:,} samples, more than an hour at "
                         f"{MAX_SOURCE_RATE:g} Hz", source=clip)
    rmse = skill.stats.get("rmse")
    if rmse is not None and rmse > COARSE_SKILL:  # the program follows the skill
        import warnings

        warnings.warn(f"{clip}: the skill reproduces the motion it was coded from to "
                      f"{1000 * rmse:.1f} mm RMS only (its budget: {skill.budget}); the "
                      "program follows the skill", stacklevel=3)
    try:
        name = registry.platform_info(skill.platform).name
    except StxError as exc:
        raise InputError(f"the skill is of platform {skill.platform!r}: {exc}",
                         source=clip) from None
    try:  # the frame is the platform's base frame, perhaps by an alias
        frame = registry.platform_info(skill.frame).name
    except StxError:
        frame = skill.frame
    if frame != name:
        raise InputError(f"the skill of platform {name!r} is coded in frame "
                         f"{skill.frame!r}, not its platform's", source=clip)
    if (skill.platform, skill.frame) != (name, name):  # named by an alias
        skill = dataclasses.replace(skill, platform=name, frame=name)
    if platform is not None and registry.platform_info(platform).name != name:
        raise InputError(f"the skill is of platform {name!r}, not {platform!r}",
                         source=clip)
    if model is not None and model.name != name:
        raise InputError(f"the skill is of platform {name!r}; its model cannot be a "
                         f"{model.name!r}", source=clip)
    if asf is not None:  # whose arm it was
        if model is not None:
            raise InputError("give --asf or --from-param asf=..., not both", source=clip)
        try:
            model = registry.platform(name, asf=asf)
        except TypeError:
            raise InputError(f"--asf says whose arm a human skill is; this skill is of "
                             f"platform {name!r}", source=clip) from None
    if model is None and skill.platform_parameters:
        model = _skill_model(registry, clip, name, skill.platform_parameters)
    try:
        if dictionary is None:
            dictionary = find_dictionary(
                skill.dictionary_id, store, also=[clip.parent], platform=name,
                advice="keep the dictionary.npz it was coded with beside it (as stx library "
                       "does) or in the store, or give --dictionary FILE")
        path = decode_skill(skill, dictionary)  # which refuses another dictionary
    except InputError as exc:
        if exc.source is not None:
            raise
        raise InputError(exc.reason, source=clip) from None
    notes = {"format": "stx skill", "dictionary": dictionary.id, "codes": skill.nnz}
    if model is not None:
        notes["platform_parameters"] = dict(model.parameters)
    recording = Recording(name, CartesianPath(path.t, path.positions, frame=name), None,
                          str(clip), notes, coded=(skill, dictionary))
    return transferable(recording, clip)

def _skill_model(registry, clip, name: str, parameters: dict):
    """The model a skill's path was measured with, from the parameters it records
    (a human arm's ASF); the platform's default, with a warning, where they cannot
    be rebuilt here (an ASF file on another machine)."""
    import warnings

    try:
        return registry.platform(name, **parameters)
    except (StxError, OSError, TypeError, ValueError) as exc:
        given = ", ".join(f"{k}={v}" for k, v in parameters.items())
        warnings.warn(f"{clip}: the skill was measured on {name} with {given}, which "
                      f"cannot be built here ({exc}); it is registered as the default "
                      f"{name} (--asf or --from-param says otherwise)", stacklevel=2)
        return None


def decode_coded(recording: Recording, goal, nnz, tol_mm):
    """:meth:`reproduce` for a skill file: its own codes decoded (towards ``goal``)."""
    from stx.core.dictionary.skill import decode_skill

    if nnz is not None or tol_mm is not None:
        raise InputError("a skill file's codes are used as they are: --nnz and --tol code "
                         "a recording (stx encode codes the skill's path again)",
                         source=recording.source)
    skill, dictionary = recording.coded
    path = recording.path
    if goal is not None:
        moved = decode_skill(skill, dictionary, goal=goal)
        path = CartesianPath(moved.t, moved.positions, frame=path.frame)
    notes = {"dictionary": dictionary.id, "codes": skill.nnz, "window": skill.window.duration,
             "overlap": skill.window.overlap, "windows": skill.n_windows,
             "reconstruction_rmse": skill.stats.get("rmse"),
             "reconstruction_max": skill.stats.get("max_error")}
    return path, notes
