"""A learned motion dictionary: its bases, their DMPs, its identity and its file.

The bases are the sparse autoencoder's decoder weights: K window shapes of
``samples`` points in 3-D (metres), relative to the window's start or mean.
Each basis is also a discrete DMP (fitted on the basis resampled densely in
normalised time 0..1); decoding uses the DMPs' rollouts, and windows are
coded against exactly those rollouts, so what the encoder measures is what
the decoder produces.

Identity: :attr:`MotionDictionary.id` is a content hash of what decoding
depends on (the bases' bytes, window length and reference, DMP settings).
A skill stores it; decoding with a dictionary of another id is refused.

File format: a NumPy ``.npz`` (never pickled objects; loaded with
``allow_pickle=False``) holding ``components``, the autoencoder's other
arrays and ``meta``, a UTF-8 JSON document stored as a uint8 array.
"""

from __future__ import annotations

import hashlib
import io
import json
import zipfile
from functools import cached_property
from pathlib import Path

import numpy as np

from ..atomic import write_bytes_atomic
from ..errors import InputError
from ..hashing import content_hash
from .dmp import DMP

FORMAT = "stx-dictionary"
VERSION = 1
#: DMP settings of the bases: kernels, density of the resampled basis they are fitted on
DEFAULT_DMP = {"n_kernels": 50, "alpha_z": 25.0, "alpha_s": 2.0, "width": 0.4,
               "fit_samples": 257, "substeps": 2}


class MotionDictionary:
    """K bases of motion windows and their DMPs.

    Parameters
    ----------
    components : ndarray, shape (K, 3 * samples)
        Bases, flattened (samples, 3) windows in metres.
    reference : {"start", "mean"}
        What the windows the bases were learned from are relative to.
    platform : str
        Name of the platform whose potential trajectories taught it.
    platform_hash : str
        Content hash of that platform's definition.
    params : dict
        JSON-ready learning parameters (trajectories, bases, seed, ...).
    dmp : dict, optional
        DMP settings (keys of :data:`DEFAULT_DMP`).
    arrays : dict of str to ndarray, optional
        Other learned arrays kept with the dictionary (the autoencoder's
        encoder), saved but not part of the identity.
    stats : dict, optional
        JSON-ready facts about the training (time, iterations, errors).
    """

    def __init__(self, components, reference="start", platform="", platform_hash="",
                 params=None, dmp=None, arrays=None, stats=None):
        components = np.array(components, dtype=float)
        if components.ndim != 2 or components.shape[1] % 3 or components.shape[1] < 12:
            raise InputError(f"dictionary components must have shape (K, 3 * samples) with "
                             f"samples >= 4, got {components.shape}")
        if not np.isfinite(components).all():
            raise InputError("dictionary components contain NaN or infinite values")
        if (np.linalg.norm(components, axis=1) <= 0).any():
            raise InputError("a dictionary basis is all zeros")
        components.setflags(write=False)
        self.components = components
        self.reference = reference
        self.platform = platform
        self.platform_hash = platform_hash
        self.params = dict(params or {})
        self.dmp_settings = {**DEFAULT_DMP, **(dmp or {})}
        self.arrays = {k: np.asarray(v) for k, v in (arrays or {}).items()}
        self.stats = dict(stats or {})
        self._plain_rollouts: dict = {}     # duration (s) -> the untransformed rollout spline

    # -- identity -------------------------------------------------------------------
    @property
    def n_bases(self) -> int:
        return self.components.shape[0]

    @property
    def samples(self) -> int:
        return self.components.shape[1] // 3

    @cached_property
    def id(self) -> str:
        """Content hash (16 hex digits) of what decoding depends on."""
        digest = hashlib.sha256(np.ascontiguousarray(self.components, dtype="<f8").tobytes())
        return content_hash({"format": FORMAT, "components": digest.hexdigest(),
                             "shape": list(self.components.shape), "reference": self.reference,
                             "dmp": self.dmp_settings})

    def bases(self) -> np.ndarray:
        """The bases as windows, shape (K, samples, 3), metres."""
        return self.components.reshape(self.n_bases, self.samples, 3)

    # -- DMPs -------------------------------------------------------------------------
    @cached_property
    def dmp(self) -> DMP:
        """One DMP over all bases at once: dimension 3K, basis k in columns 3k..3k+2.

        Fitted in normalised time (duration 1) on each basis resampled to
        ``fit_samples`` points by a cubic spline.
        """
        from scipy.interpolate import CubicSpline

        s = self.dmp_settings
        u = np.linspace(0.0, 1.0, self.samples)
        dense_u = np.linspace(0.0, 1.0, int(s["fit_samples"]))
        stacked = self.bases().transpose(1, 0, 2).reshape(self.samples, -1)   # (samples, 3K)
        dense = CubicSpline(u, stacked, axis=0)(dense_u)
        return DMP(int(s["n_kernels"]), alpha_z=float(s["alpha_z"]), alpha_s=float(s["alpha_s"]),
                   width=float(s["width"]), substeps=int(s["substeps"])).fit(dense_u, dense)

    def rollout_function(self, transform=None, duration=1.0):
        """The bases' DMP rollouts as a function of window fractions.

        Returns ``f(u)`` giving shape (K, len(u), 3) for fractions ``u`` in
        [0, 1]. ``transform`` (3 x 3) moves every basis by the same linear
        map (a new goal's similarity); ``duration`` is the window's length
        in seconds (DMP time scaling; the shapes do not depend on it).

        Without a transform the rollout of each duration is integrated once
        and kept (coding and decoding ask for the same ones).
        """
        K = self.n_bases
        if transform is None:
            key = float(duration)
            if key not in self._plain_rollouts:
                self._plain_rollouts[key] = self.dmp.rollout_function(None, None, duration)
            spline = self._plain_rollouts[key]
        else:
            M = np.kron(np.eye(K), np.asarray(transform, float))
            spline = self.dmp.rollout_function(M @ self.dmp.start_, M @ self.dmp.goal_,
                                               duration, M)

        def bases_at(u):
            u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
            return spline(u * duration).reshape(u.size, K, 3).transpose(1, 0, 2)

        return bases_at

    def rollouts(self, fractions, transform=None, duration=1.0) -> np.ndarray:
        """The bases' DMP rollouts at ``fractions`` (m,) of the window, shape (K, m, 3)."""
        return self.rollout_function(transform, duration)(fractions)

    @cached_property
    def atoms(self) -> np.ndarray:
        """Rollouts at the window's samples, flattened: shape (K, 3 * samples).

        The coder codes windows against these, so encoder and decoder agree.
        """
        atoms = self.rollouts(np.linspace(0.0, 1.0, self.samples)).reshape(self.n_bases, -1)
        atoms.setflags(write=False)  # cached: a caller's edit would change every coding
        return atoms

    # -- files -------------------------------------------------------------------------
    def meta(self) -> dict:
        return {"format": FORMAT, "version": VERSION, "id": self.id, "reference": self.reference,
                "platform": self.platform, "platform_hash": self.platform_hash,
                "samples": self.samples, "n_bases": self.n_bases, "params": self.params,
                "dmp": self.dmp_settings, "stats": self.stats}

    def to_bytes(self) -> bytes:
        buffer = io.BytesIO()
        meta = np.frombuffer(json.dumps(self.meta(), sort_keys=True).encode(), dtype=np.uint8)
        np.savez_compressed(buffer, components=self.components, meta=meta,
                            **{f"extra_{k}": v for k, v in self.arrays.items()})
        return buffer.getvalue()

    def save(self, path) -> Path:
        """Write the dictionary to ``path`` (.npz) atomically; returns the path."""
        return write_bytes_atomic(path, self.to_bytes())

    @property
    def nbytes(self) -> int:
        """Bytes of the bases as float64 (what a library must hold to decode)."""
        return int(self.components.size * 8)

    @classmethod
    def load(cls, path) -> "MotionDictionary":
        """Read a dictionary file; a corrupt or foreign file raises InputError."""
        path = Path(path)
        try:
            # opened here, so that the file is closed when np.load refuses it
            with open(path, "rb") as file:
                if not zipfile.is_zipfile(file):  # else numpy takes it for a pickle
                    raise InputError("not an stx dictionary (not an .npz archive)", source=path)
                file.seek(0)
                with np.load(file, allow_pickle=False) as data:
                    names = set(data.files)
                    if not {"components", "meta"} <= names:
                        raise InputError("not an stx dictionary (components or meta missing)",
                                         source=path)
                    meta = json.loads(bytes(data["meta"].astype(np.uint8)).decode())
                    components = data["components"]
                    arrays = {k[len("extra_"):]: data[k] for k in names
                              if k.startswith("extra_")}
        except InputError:
            raise
        except FileNotFoundError:
            raise
        except (OSError, ValueError, KeyError, zipfile.BadZipFile, EOFError,
                UnicodeDecodeError) as exc:
            raise InputError(f"not a readable stx dictionary ({type(exc).__name__}: {exc})",
                             source=path) from None
        if meta.get("format") != FORMAT or meta.get("version") != VERSION:
            raise InputError(f"not an stx dictionary of version {VERSION} (format "
                             f"{meta.get('format')!r}, version {meta.get('version')!r})", source=path)
        dictionary = cls(components, meta["reference"], meta.get("platform", ""),
                         meta.get("platform_hash", ""), meta.get("params"), meta.get("dmp"),
                         arrays, meta.get("stats"))
        if dictionary.id != meta.get("id"):
            raise InputError(f"dictionary content does not match its id {meta.get('id')!r} "
                             "(the file is corrupt)", source=path)
        return dictionary

    def __repr__(self):
        return (f"MotionDictionary(id={self.id!r}, platform={self.platform!r}, "
                f"bases={self.n_bases}, samples={self.samples}, reference={self.reference!r})")
