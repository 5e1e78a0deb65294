"""Content hashes of plain (JSON-ready) definitions, used as cache and library keys."""

from __future__ import annotations

import hashlib
import json

import numpy as np


def _plain(obj):
    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _plain(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        # 12 significant digits: stable across platforms' last-bit rounding.
        return float(f"{float(obj):.12g}")
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def content_hash(definition) -> str:
    """A 16-hex-digit SHA-256 prefix of ``definition`` (dicts, lists, numbers, strings, arrays)."""
    text = json.dumps(_plain(definition), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]
