"""The generic controller's programs as motion sources.

A trajectory CSV or ROS JSON that :class:`~.controller.ChainController`
writes for a platform becomes a :class:`~stx.core.Recording` of that
platform's own motion (joints, and the tool path with orientations by forward
kinematics), so a third-party robot's program can be transferred on to
another robot. The registry makes one reader class per platform the generic
controller drives (:func:`program_reader`); each claims a file by its joint
names: the CSV's header ``t`` and exactly the platform's joints, or a JSON
object whose ``joint_names`` are they.
"""

from __future__ import annotations

import json
from pathlib import Path

from stx.core.recording import Recording


def program_reader(platform_cls) -> type:
    """The reader class of ``platform_cls``'s generic programs (name ``<platform>-program``)."""
    joints = tuple(platform_cls.joint_names)

    class ChainProgramReader:
        name = f"{platform_cls.name}-program"
        platform_name = platform_cls.name
        extensions = (".csv", ".json")
        options = ()

        def claims(self, path: Path, head: bytes) -> bool:
            text = head.decode("utf-8", "replace").lstrip("\ufeff \t\r\n")
            if text.startswith("{"):
                start = text.find('"joint_names"')
                if start < 0:
                    return False
                listing = text[start:].partition("]")[0] + "]"  # "joint_names": [...]
                try:
                    listed = json.loads("{" + listing + "}")["joint_names"]
                except (ValueError, KeyError):
                    return False
                return isinstance(listed, list) and sorted(map(str, listed)) == sorted(joints)
            header = [c.strip() for c in text.splitlines()[0].split(",")] if text else []
            return bool(header) and header[0] == "t" and sorted(header[1:]) == sorted(joints)

        def read(self, path, platform=None, **options) -> Recording:
            from .controller import ChainController

            platform = platform_cls() if platform is None else platform
            trajectory = ChainController(platform).read(path)
            return Recording.of_program(trajectory, platform, str(path),
                                        {"format": self.name, "samples": len(trajectory)})

    ChainProgramReader.__qualname__ = f"ChainProgramReader[{platform_cls.name}]"
    return ChainProgramReader
