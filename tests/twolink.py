"""A two-link test platform with a reader and a controller for a tiny CSV format.

Used by the registry and verification tests as a plugin registered from a
script; it is test scaffolding around the code under test, not a mock of it.
"""

from pathlib import Path

import numpy as np

from stx.core import (CartesianPath, ChainPlatform, InputError, JointLimits, JointTrajectory,
                      Recording, dh_chain)
from stx.plugins import hookimpl


class TwoLink(ChainPlatform):
    name = "twolink"
    joint_names = ("a", "b")
    description = "planar two-link arm, 0.5 m links"

    def __init__(self):
        chain = dh_chain(self.joint_names, [(0, 0, 0.5, 0), (0, 0, 0.5, 0)])
        limits = JointLimits(self.joint_names, [-2, -2], [2, 2], [1, 1], [5, 5], [50, 50])
        super().__init__(chain, limits, {})


def read_joint_csv(path):
    lines = Path(path).read_text().splitlines()
    if not lines or lines[0] != "t,a,b":
        raise InputError("header must be 't,a,b'", source=path, line=1)
    rows = []
    for number, line in enumerate(lines[1:], start=2):
        try:
            rows.append([float(v) for v in line.split(",")])
        except ValueError:
            raise InputError("not a number", source=path, line=number) from None
    data = np.array(rows)
    return JointTrajectory(data[:, 0], data[:, 1:], ("a", "b"))


class JointCsvReader:
    name = "twolink-csv"
    platform_name = "twolink"
    extensions = (".csv",)

    def claims(self, path, head):
        return head.startswith(b"t,a,b")

    def read(self, path, platform=None, **options):
        platform = platform or TwoLink()
        joints = read_joint_csv(path)
        path_ = CartesianPath(joints.t, platform.tool_positions(joints.positions), frame="twolink")
        return Recording("twolink", path_, joints, str(path), {"format": self.name})


class TwoLinkController:
    platform_name = "twolink"
    formats = (".csv",)

    def __init__(self, platform):
        self.platform = platform

    def read(self, file):
        return read_joint_csv(file)


class Plugin:
    @staticmethod
    @hookimpl
    def stx_platforms():
        return [TwoLink]

    @staticmethod
    @hookimpl
    def stx_readers():
        return [JointCsvReader]

    @staticmethod
    @hookimpl
    def stx_controllers():
        return [TwoLinkController]
