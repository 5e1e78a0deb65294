"""The UR5 plugin passes stx's conformance checks and is found through its entry point."""

import json
import subprocess
import sys

import numpy as np

from stx.plugins.registry import load_registry
from stx.plugins.testing import check_platform_class, check_skeleton
from stx_ur5 import UR5


def test_conforms_to_the_skeleton_contract():
    check_platform_class(UR5)
    check_skeleton(UR5())


def test_zero_pose_matches_the_dh_table_by_hand():
    # At zero every theta is 0: x = a2 + a3, y = -(d4 + d6), z = d1 - d5.
    tip = UR5().tool_positions(np.zeros(6))
    np.testing.assert_allclose(tip, [-0.425 - 0.39225, -(0.10915 + 0.0823), 0.089159 - 0.09465],
                               atol=1e-12)


def test_registry_finds_it_through_the_entry_point():
    info = load_registry().platform_info("ur5")
    assert info.distribution == "stx-ur5"
    assert info.cls is UR5


def test_stx_platforms_lists_it():
    out = subprocess.run([sys.executable, "-m", "stx.cli", "platforms", "--json"],
                         capture_output=True, text=True, check=True).stdout
    names = {p["name"]: p for p in json.loads(out)["platforms"]}
    assert names["ur5"]["distribution"] == "stx-ur5"
    assert names["ur5"]["joints"] == list(UR5.joint_names)
