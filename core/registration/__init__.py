"""Registration between platforms' workspaces (thesis sections 3.2 and 5.2).

* :mod:`.umeyama`: closed-form similarity from correspondences; initial guesses.
* :mod:`.icp`: :class:`ScaleICP`, the estimator (``stx.core.interfaces.Registrar``).
* :mod:`.motions`: the shared standard motions ("sweep", "reach", "raise").
* :mod:`.platforms`: :func:`register_platforms`, one pair of platforms.
* :mod:`.graph`, :mod:`.averaging`: chains of registrations, Sim(3) averaging on loops.
* :mod:`.store`: the on-disk cache under ``$STX_HOME``.
* :mod:`.clouds`: point clouds from .npy and .csv files.

All points are metres; transforms are :class:`~stx.core.sim3.Sim3`.
"""

from .averaging import average_sim3, loop_inconsistency
from .clouds import read_cloud
from .graph import Chain, Edge, RegistrationGraph
from .icp import ScaleICP
from .motions import STANDARD_MOTIONS, matched_paths
from .platforms import PairRegistration, pair_key, register_platforms, workspace_cloud
from .store import RegistrationStore, default_home
from .umeyama import (extent_scale, guess_from_correspondences, guess_from_extents,
                      principal_extent, umeyama)

__all__ = [
    "Chain", "Edge", "PairRegistration", "RegistrationGraph", "RegistrationStore",
    "STANDARD_MOTIONS", "ScaleICP", "average_sim3", "default_home", "extent_scale",
    "guess_from_correspondences", "guess_from_extents", "loop_inconsistency", "matched_paths",
    "pair_key", "principal_extent", "read_cloud", "register_platforms", "umeyama",
    "workspace_cloud",
]
