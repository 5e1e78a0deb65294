"""A URDF file named where a platform is: ``--to mh5.urdf`` or ``--to baxter.urdf#right_hand``.

The registry turns such a name into a plugin of its own (:func:`urdf_plugin`):
a :class:`~stx.core.urdf_platform.UrdfPlatform` read from the file (the chain
from its root link to ``#TIP``, by default the end of its longest chain),
named after the file's ``<robot name>`` (``urdf_`` before it when that name is
taken), and a registration pair with Baxter, so the human reaches it through
Baxter. The generic controller drives it. Its ``ahead`` is +x of the base
link (ROS's convention, REP 103).
"""

from __future__ import annotations

import re
from pathlib import Path

from stx.core.errors import InputError

from . import hookimpl

SUFFIX = ".urdf"
#: the platform the robot is registered with
PAIRED_WITH = "baxter"


def is_urdf_name(name: str) -> bool:
    """Whether a platform name names a URDF file (``PATH.urdf`` or ``PATH.urdf#TIP``)."""
    return name.lower().endswith(SUFFIX) or name.rpartition("#")[0].lower().endswith(SUFFIX)


def split_name(name: str) -> tuple[Path, str | None]:
    """``(file, tip link or None)`` of ``PATH.urdf[#TIP]``; InputError if there is no file."""
    path, _, tip = name.rpartition("#") if "#" in name else (name, "", "")
    if Path(name).expanduser().is_file():   # a '#' in the file's own name
        path, tip = name, ""
    file = Path(path).expanduser()
    if not file.is_file():
        raise InputError(f"no URDF file {path!r}")
    return file.resolve(), tip or None


def platform_class(file, tip=None, name=None, ahead=(1.0, 0.0, 0.0), taken=()) -> type:
    """A :class:`UrdfPlatform` subclass for ``file`` (its chain to ``tip``), called ``name``
    (default: the robot's name in the file, made a valid platform name, ``urdf_`` before it
    when it is one of ``taken``, and ``_2``, ``_3``, ... after that when that is taken too:
    Baxter's two arms from one file)."""
    from stx.core.urdf import TiedTipsError, read_urdf_arm
    from stx.core.urdf_platform import UrdfPlatform

    try:
        arm = read_urdf_arm(file, tip_link=tip)
    except TiedTipsError as exc:  # several arms: say how to choose one
        raise InputError(f"{exc.tips_tie()}: name one as {Path(file).name}#LINK",
                         exc.source) from None
    if name is None:
        name = re.sub(r"[^a-z0-9_]+", "_", (arm.robot or Path(file).stem).lower()).strip("_")
        name = name or "robot"
        if name in taken:
            name = f"urdf_{name}"
        stem, k = name, 1
        while name in taken:
            k += 1
            name = f"{stem}_{k}"
    attributes = {"name": name, "urdf": str(file), "tip_link": arm.tip_link,
                  "ahead": tuple(float(v) for v in ahead),
                  "description": f"{arm.robot or name} from {Path(file).name} (URDF, "
                                 f"{arm.base_link} to {arm.tip_link})"}
    return type(f"Urdf_{name}", (UrdfPlatform,), attributes)


def urdf_plugin(file, tip=None, name=None, ahead=(1.0, 0.0, 0.0), taken=()):
    """A plugin object providing :func:`platform_class`'s platform, paired with Baxter;
    its ``platform_name`` is the platform's name."""
    cls = platform_class(file, tip, name, ahead, taken)

    class UrdfPlugin:
        platform_name = cls.name

        @hookimpl
        def stx_platforms(self):
            return [cls]

        @hookimpl
        def stx_registration_pairs(self):
            return [(cls.name, PAIRED_WITH)]

    return UrdfPlugin()
