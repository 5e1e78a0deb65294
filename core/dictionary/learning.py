"""Learning a platform's dictionary from its potential trajectories.

Training windows: each of the platform's ``n_trajectories`` potential
trajectories (thesis 3.1: four random joint anchors, smooth, through forward
kinematics) gives one window, a random stretch of ``crop`` (a fraction of the
whole trajectory, drawn uniformly in the range) resampled to the window's
``samples`` points and expressed relative to its start or mean. Stretches,
rather than whole trajectories, because a skill's windows are cut out of
the middle of motions: they start and end moving, which a whole potential
trajectory (it starts and ends at an anchor) rarely does.

The sparse autoencoder (:mod:`.autoencoder`) learns ``n_bases`` bases from
them; the decoder weights become the :class:`~.model.MotionDictionary`.
"""

from __future__ import annotations

import time

import numpy as np

from ..errors import InputError
from .autoencoder import SparseAutoencoder
from .model import MotionDictionary

#: learning parameters and their defaults (part of a stored dictionary's key)
LEARN_DEFAULTS = {
    "n_trajectories": 10000,
    "n_bases": 25,
    "seed": 0,
    "samples": 33,
    "reference": "start",
    "crop": [0.1, 0.3],
    "dense_samples": 200,
    "sparsity": 0.05,
    "beta": 3.0,
    "weight_decay": 1e-4,
    "max_iter": 400,
    "whiten": None,
    "whiten_epsilon": 1e-4,
    "init": "pca",
    "init_gain": 0.2,
}


def learning_params(**overrides) -> dict:
    """The full parameter set: defaults updated by ``overrides`` (unknown names are errors)."""
    unknown = set(overrides) - set(LEARN_DEFAULTS)
    if unknown:
        raise InputError(f"unknown learning parameter(s): {', '.join(sorted(unknown))}; "
                         f"known: {', '.join(LEARN_DEFAULTS)}")
    params = {**LEARN_DEFAULTS, **{k: v for k, v in overrides.items() if v is not None}}
    params["crop"] = [float(c) for c in params["crop"]]
    lo, hi = params["crop"]
    if not 0 < lo <= hi <= 1:
        raise InputError(f"crop must be fractions 0 < low <= high <= 1, got {params['crop']}")
    if params["whiten"] is not None:
        params["whiten"] = int(params["whiten"])
    for name in ("n_trajectories", "n_bases", "samples", "dense_samples", "max_iter"):
        if int(params[name]) != params[name] or params[name] < 1:
            raise InputError(f"{name} must be a positive whole number, got {params[name]!r}")
        params[name] = int(params[name])
    if params["n_trajectories"] < 2:
        raise InputError("learning needs at least 2 potential trajectories")
    if params["samples"] < 4:
        raise InputError("windows need at least 4 samples")
    return params


def crop_windows(paths, samples: int, crop, reference: str, seed) -> np.ndarray:
    """One random stretch of each path, resampled and made relative.

    Parameters
    ----------
    paths : ndarray, shape (n, m, 3)
        Densely sampled paths (metres), samples evenly spaced in time.
    samples : int
        Points per window.
    crop : (low, high)
        Stretch length as a fraction of a path, drawn uniformly.
    reference : {"start", "mean"}
    seed : int or numpy Generator

    Returns
    -------
    ndarray, shape (n, 3 * samples), metres.
    """
    paths = np.asarray(paths, dtype=float)
    n, m, _ = paths.shape
    rng = np.random.default_rng(seed)
    length = rng.uniform(crop[0], crop[1], n)
    first = rng.uniform(0.0, 1.0 - length)
    where = (first[:, None] + length[:, None] * np.linspace(0.0, 1.0, samples)) * (m - 1)
    left = np.clip(np.floor(where).astype(int), 0, m - 2)
    frac = (where - left)[..., None]
    rows = np.arange(n)[:, None]
    windows = paths[rows, left] * (1 - frac) + paths[rows, left + 1] * frac
    point = windows[:, :1] if reference == "start" else windows.mean(axis=1, keepdims=True)
    return (windows - point).reshape(n, -1)


def training_windows(platform, params: dict) -> np.ndarray:
    """The training windows of ``platform`` for ``params``: shape (n_trajectories, 3 * samples)."""
    paths = platform.potential_trajectories(params["n_trajectories"], params["dense_samples"],
                                            params["seed"])
    # a separate stream for the stretches, so they do not repeat the anchors' draws
    rng = np.random.default_rng([int(params["seed"]), 1])
    return crop_windows(paths, params["samples"], params["crop"], params["reference"], rng)


def learn_dictionary(platform, progress=None, **overrides) -> MotionDictionary:
    """Learn ``platform``'s dictionary.

    Parameters
    ----------
    platform : Skeleton
        Needs ``name``, ``definition()`` and ``potential_trajectories(n, samples, seed)``.
    progress : callable, optional
        ``progress(done, total)`` after each training iteration.
    **overrides
        Learning parameters (see :data:`LEARN_DEFAULTS`).
    """
    from ..hashing import content_hash

    params = learning_params(**overrides)
    started = time.perf_counter()
    X = training_windows(platform, params)
    sampled = time.perf_counter()
    total = params["max_iter"]

    def report(iteration, cost):
        if progress is not None:
            progress(min(iteration, total), total)

    sae = SparseAutoencoder(params["n_bases"], sparsity=params["sparsity"], beta=params["beta"],
                            weight_decay=params["weight_decay"], max_iter=params["max_iter"],
                            whiten=params["whiten"], whiten_epsilon=params["whiten_epsilon"],
                            init=params["init"], init_gain=params["init_gain"],
                            random_state=params["seed"], callback=report).fit(X)
    if progress is not None:
        progress(total, total)
    finished = time.perf_counter()
    stats = {"sampling_seconds": round(sampled - started, 3),
             "training_seconds": round(finished - sampled, 3),
             "iterations": int(sae.n_iter_), "loss": float(sae.loss_),
             "training_rms": float(np.sqrt(np.mean(
                 (sae.inverse_transform(sae.transform(X)) - X) ** 2) * 3))}
    components = sae.components_.copy()
    if params["reference"] == "start":
        # every training window is exactly 0 at its first sample; what the decoder
        # weights hold there is numerical noise, and a window must start at its start
        components[:, :3] = 0.0
    arrays = {"encoder_weights": sae.encoder_weights_, "encoder_bias": sae.encoder_bias_,
              "intercept": sae.intercept_, "mean": sae.mean_, "input_map": sae.input_map_}
    return MotionDictionary(components, params["reference"], platform.name,
                            content_hash(platform.definition()), params, arrays=arrays,
                            stats=stats)
