"""Point clouds from files: .npy (an (n, 3) array) or .csv (x, y, z per line), metres."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError


def read_cloud(path) -> np.ndarray:
    """Read an (n, 3) cloud in metres from ``path`` (.npy or .csv).

    CSV: one point per line, three comma-separated numbers; blank lines and
    lines starting with ``#`` are skipped, and so is a first line that is a
    header (not numbers). Raises InputError naming the file and line (CSV)
    or the row (NPY) for anything else.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".npy":
        return _read_npy(path)
    if suffix in (".csv", ".txt"):
        return _read_csv(path)
    raise InputError(f"unknown cloud format {suffix or '(none)'!r}; use .npy or .csv", source=path)


def _read_npy(path: Path) -> np.ndarray:
    try:
        data = np.load(path, allow_pickle=False)
    except FileNotFoundError:
        raise
    except (OSError, ValueError) as exc:
        raise InputError(f"not a readable .npy array ({exc})", source=path) from None
    if data.ndim != 2 or data.shape[1] != 3 or not np.issubdtype(data.dtype, np.number):
        raise InputError(f"array has shape {data.shape} and type {data.dtype}, "
                         "expected (n, 3) numbers", source=path)
    data = data.astype(float)
    bad = ~np.isfinite(data).all(axis=1)
    if bad.any():
        row = int(np.argmax(bad))
        raise InputError(f"row {row} is not finite: {data[row].tolist()}", source=path)
    return data


def _read_csv(path: Path) -> np.ndarray:
    points = []
    with open(path, encoding="utf-8", errors="replace") as handle:
        for number, line in enumerate(handle, start=1):
            text = line.strip()
            if not text or text.startswith("#"):
                continue
            fields = [f.strip() for f in text.split(",")]
            try:
                values = [float(f) for f in fields]
            except ValueError:
                if not points and number == 1:
                    continue  # a header line
                raise InputError(f"{text!r} is not three numbers", source=path,
                                 line=number) from None
            if len(values) != 3:
                raise InputError(f"{len(values)} values, expected x, y, z", source=path,
                                 line=number)
            if not np.isfinite(values).all():
                raise InputError(f"non-finite value in {text!r}", source=path, line=number)
            points.append(values)
    if not points:
        raise InputError("no points", source=path)
    return np.array(points, dtype=float)
