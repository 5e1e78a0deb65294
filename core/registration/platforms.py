"""Registering two platforms' workspaces (thesis section 3.2 and 5.2).

The initial guess comes from the platforms' matched standard motions (scale
from the ratio of extents, eq. 3.16; rotation and translation from Umeyama
on the ordered correspondences); Scale-ICP then lays the source platform's
potential-trajectory cloud (thesis 3.1) onto the target's.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..hashing import content_hash
from ..potential import sampling_key
from ..sim3 import Sim3
from .icp import ScaleICP
from .motions import matched_paths
from .tool_offset import tool_offset
from .umeyama import guess_from_correspondences

#: Defaults of a platform registration: 1,000 potential trajectories of 20
#: samples per platform (20,000 tool points), seed 0.
TRAJECTORIES = 1000
SAMPLES = 20
SEED = 0
#: Part of every cache key: stored registrations of another format are recomputed.
FORMAT_VERSION = 2  # 2: with the tool-frame offset


@dataclass(frozen=True)
class PairRegistration:
    """The result of registering ``source`` onto ``target``.

    transform : Sim3, source base frame -> target base frame.
    rms : float, metres (target frame), RMS of the kept closest pairs.
    inlier_fraction : float, share of source points kept.
    target_inlier_fraction : float, share of target points kept.
    iterations : int, Scale-ICP updates.
    relative_rms : float, ``rms`` over the target cloud's RMS radius; it does
        not change with a platform's scale, so it adds up along chains.
    init : Sim3, the guess from the standard motions.
    motion_rms : float, metres, RMS distance between the source's standard
        motions mapped by ``transform`` and the target's.
    motions : tuple of str, the standard motions matched.
    source, target : str, platform names; ``key`` the cache key.
    tool_offset : ndarray (3, 3), the tool-frame offset X on the matched
        motions (:mod:`.tool_offset`): a source tool orientation R_a maps to
        ``transform.rotation @ R_a @ tool_offset``.
    tool_offset_residual : float, median angle (rad) by which the matched
        motions' orientations miss that constant offset.
    """

    source: str
    target: str
    transform: Sim3
    rms: float
    inlier_fraction: float
    target_inlier_fraction: float
    iterations: int
    relative_rms: float
    init: Sim3
    motion_rms: float
    motions: tuple
    key: str = ""
    settings: dict = field(default_factory=dict)
    tool_offset: np.ndarray = field(default_factory=lambda: np.eye(3))
    tool_offset_residual: float = 0.0

    def inverse(self) -> "PairRegistration":
        """The same registration read from target to source (residuals in the source frame)."""
        s = self.transform.scale
        return PairRegistration(self.target, self.source, self.transform.inverse(), self.rms / s,
                                self.target_inlier_fraction, self.inlier_fraction, self.iterations,
                                self.relative_rms, self.init.inverse(), self.motion_rms / s,
                                self.motions, self.key, dict(self.settings),
                                np.asarray(self.tool_offset).T, self.tool_offset_residual)

    def to_dict(self) -> dict:
        """JSON-ready; the transform's keys (scale, rotation, translation) at top level."""
        out = {"source": self.source, "target": self.target}
        out.update(self.transform.to_dict())
        out.update({"rms": self.rms, "inlier_fraction": self.inlier_fraction,
                    "target_inlier_fraction": self.target_inlier_fraction,
                    "iterations": self.iterations, "relative_rms": self.relative_rms,
                    "init": self.init.to_dict(), "motion_rms": self.motion_rms,
                    "motions": list(self.motions), "key": self.key,
                    "settings": dict(self.settings),
                    "tool_offset": np.asarray(self.tool_offset).tolist(),
                    "tool_offset_residual": self.tool_offset_residual})
        return out

    @classmethod
    def from_dict(cls, data: dict) -> "PairRegistration":
        return cls(data["source"], data["target"], Sim3.from_dict(data), float(data["rms"]),
                   float(data["inlier_fraction"]), float(data["target_inlier_fraction"]),
                   int(data["iterations"]), float(data["relative_rms"]),
                   Sim3.from_dict(data["init"]), float(data["motion_rms"]),
                   tuple(data["motions"]), data.get("key", ""), dict(data.get("settings", {})),
                   np.array(data["tool_offset"], dtype=float), float(data["tool_offset_residual"]))


def registration_settings(trajectories: int = TRAJECTORIES, samples: int = SAMPLES,
                          seed: int = SEED, estimator: ScaleICP | None = None) -> dict:
    """Everything besides the platforms that decides a registration (part of its key)."""
    params = (ScaleICP() if estimator is None else estimator).get_params()
    return {"trajectories": int(trajectories), "samples": int(samples), "seed": int(seed),
            "estimator": {k: v for k, v in params.items()
                          if not isinstance(v, np.random.Generator)}}


def pair_key(source, target, motions=None, settings: dict | None = None) -> str:
    """Content hash of both platforms' definitions, the motions and the settings."""
    sampled = {f"{name}_sampling": sampling_key(platform.limits)
               for name, platform in (("source", source), ("target", target))}
    sampled = {name: key for name, key in sampled.items() if key}   # none: the keys as before
    return content_hash({"format": FORMAT_VERSION,
                         "source": source.definition(), "target": target.definition(),
                         "motions": None if motions is None else list(motions),
                         "settings": dict(settings or {}), **sampled})


def workspace_cloud(platform, trajectories: int = TRAJECTORIES, samples: int = SAMPLES,
                    seed: int = SEED) -> np.ndarray:
    """Tool points (trajectories * samples, 3), metres, of the platform's potential trajectories."""
    return np.asarray(platform.potential_trajectories(trajectories, samples, seed=seed)).reshape(-1, 3)


def register_platforms(source, target, motions=None, trajectories: int = TRAJECTORIES,
                       samples: int = SAMPLES, seed: int = SEED, estimator: ScaleICP | None = None,
                       progress=None) -> PairRegistration:
    """Register platform ``source`` onto platform ``target`` (Skeleton instances).

    Parameters
    ----------
    motions : sequence of str, optional
        Standard motions to match (default: every motion both have).
    trajectories, samples, seed
        Size and seed of each platform's potential-trajectory cloud.
    estimator : ScaleICP, optional
        A configured estimator (default ``ScaleICP()``).
    progress : callable(done, total, label), optional
        Told about each of the four steps as it starts.

    Raises InputError for mismatched standard motions and RegistrationError
    when Scale-ICP diverges.
    """
    def report(done, label):
        if progress is not None:
            progress(done, 4, label)

    report(0, "standard motions")
    p_std, q_std, names = matched_paths(source, target, motions)
    init = guess_from_correspondences(p_std, q_std)
    report(1, f"{source.name} workspace")
    p = workspace_cloud(source, trajectories, samples, seed)
    report(2, f"{target.name} workspace")
    q = workspace_cloud(target, trajectories, samples, seed)
    report(3, "Scale-ICP")
    settings = registration_settings(trajectories, samples, seed, estimator)
    icp = ScaleICP() if estimator is None else estimator
    icp.fit(p, q, init)
    report(4, "done")
    size = float(np.sqrt(((q - q.mean(axis=0)) ** 2).sum(axis=1).mean()))
    motion_rms = float(np.sqrt(((icp.transform_.apply(p_std) - q_std) ** 2).sum(axis=1).mean()))
    offset, residual = matched_tool_offset(source, target, names, icp.transform_.rotation)
    return PairRegistration(source.name, target.name, icp.transform_, icp.rms_,
                            icp.inlier_fraction_, icp.target_inlier_fraction_, icp.n_iter_,
                            icp.rms_ / size, init, motion_rms, tuple(names),
                            pair_key(source, target, motions, settings), settings,
                            offset, float(np.median(residual)))


def matched_tool_offset(source, target, names, rotation):
    """Tool-frame offset (3, 3) and per-sample residuals (rad) over the named
    standard motions of both platforms (:func:`.tool_offset.tool_offset`)."""
    ms, mt = source.standard_motions(), target.standard_motions()
    ra = np.concatenate([source.fk(ms[n].positions)[:, :3, :3] for n in names])
    rb = np.concatenate([target.fk(mt[n].positions)[:, :3, :3] for n in names])
    return tool_offset(ra, rb, rotation)
