"""Rate-distortion on real motion: stx against PCA, MiniBatchDictionaryLearning and a B-spline.

Run: ``.venv/bin/python benchmarks/bench_rate_distortion.py [--raw] [--quick] [--windows]``

Data: every CMU clip in ../shared/data/cmu (the right hand's path in the
human arm frame, 120 Hz, filtered as ``stx encode`` codes it unless --raw),
read through the plugin registry. All dictionaries learn from the same
training windows: stretches of the human platform's 10,000 potential
trajectories (:func:`stx.core.dictionary.learning.training_windows`).

Every method codes windows relative to their start, in closed loop (no
per-window offset is stored), with float16 weights. Bytes per second of
motion count everything a decoder needs:

* stx: ``encode_path`` with a tolerance (its default use): Lasso codes on the
  sparse autoencoder's bases (DMP rollouts); per window the support as K
  bits and a float16 per non-zero; the window duration (0.2-0.5 s) chosen
  per skill as the one meeting the tolerance in the fewest bytes.
* PCA (``pca``): the first k principal components of every 0.3 s window, k
  fixed per clip (no support needed), as PCA is used.
* MBDL (``mbdl``): scikit-learn's MiniBatchDictionaryLearning, OMP codes
  with a fixed number of non-zeros per 0.3 s window, stored like stx's.
* Ablations ``pca-rc`` and ``mbdl-rc``: the same dictionaries given stx's
  coder features, the per-window tolerance (PCA: one byte per window for
  k) and the best window duration, i.e. the lower envelope over every
  duration stx may choose. They show how much of stx's lead is its coder.
* B-spline: least-squares cubic B-spline per axis with uniform knots and as
  many float32 coefficients as the budget pays for (``bspline``; the
  float16 variant ``bspline16`` is shown for reference, not as a target).

Raw float32 x, y, z at 120 Hz (1,440 bytes/s) is 1x. RMSE is over every
original sample, mm. Targets: stx beats PCA and MBDL at every budget, and at
10x its RMSE is below the B-spline's on every clip.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
CMU = REPO.parent / "shared" / "data" / "cmu"
RAW_RATE = 1440.0                   # bytes/s of float32 xyz at 120 Hz
RATIOS = (5, 8, 10, 15, 20, 30, 40)
TOLERANCES_MM = (0.05, 0.1, 0.2, 0.35, 0.5, 0.75, 1, 1.5, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48)


# -- baselines on the same windows ------------------------------------------------------
class WindowCodec:
    """Closed-loop window codec for a baseline dictionary (atoms as rows, metres).

    ``code(x)`` returns (weights, stored bytes) for one window relative to
    its start; decoding evaluates atoms between their samples by cubic splines.
    """

    def __init__(self, atoms, spec):
        from scipy.interpolate import CubicSpline

        self.atoms = np.asarray(atoms, dtype=float)
        self.spec = spec
        self.shapes = self.atoms.reshape(len(self.atoms), spec.samples, 3)
        self.spline = CubicSpline(spec.fractions, self.shapes, axis=1)

    def run(self, path, code):
        from stx.core.dictionary.windows import reassemble, resample_windows

        spec = self.spec
        starts, windows = resample_windows(path.t, path.positions, spec)
        hop = int(round(spec.hop_steps))
        point = path.positions[0].astype(float)
        points, weights, nbytes = [], [], 0
        for target in windows:
            w, b = code((target - point).ravel())
            w = w.astype(np.float16).astype(float)
            points.append(point)
            weights.append(w)
            nbytes += b
            point = point + w @ self.shapes[:, hop, :]

        def evaluate(k, u):
            return points[k] + np.einsum("i,imj->mj", weights[k], self.spline(u))

        decoded = reassemble(path.t, starts, spec, evaluate)
        rmse = float(np.sqrt(np.mean(np.sum((decoded - path.positions) ** 2, axis=1))))
        return rmse, nbytes + 48  # start point and time base, as stx stores them


def pca_coders(components, samples):
    Q = np.linalg.qr(np.asarray(components).T)[0]          # orthonormal, leading order kept
    K = Q.shape[1]

    def fixed(k):
        def code(x):
            c = np.zeros(K)
            c[:k] = x @ Q[:, :k]
            return c, 2 * k
        return code

    def tolerant(tol):
        def code(x):
            c = x @ Q
            left = x @ x - np.cumsum(c ** 2)
            allowed = tol ** 2 * samples
            k = 0 if x @ x <= allowed else (int(np.argmax(left <= allowed)) + 1
                                             if (left <= allowed).any() else K)
            out = np.zeros(K)
            out[:k] = c[:k]
            return out, 1 + 2 * k
        return code

    return Q.T, fixed, tolerant


def omp_coders(components, samples):
    from sklearn.linear_model import orthogonal_mp_gram

    D = np.asarray(components, dtype=float)
    norms = np.linalg.norm(D, axis=1)
    unit = D / norms[:, None]
    gram = unit @ unit.T
    K = len(D)
    support_bytes = K / 8

    def omp(x, **budget):
        import warnings

        with warnings.catch_warnings():   # "ended prematurely": the budget is not reachable
            warnings.simplefilter("ignore", RuntimeWarning)
            return orthogonal_mp_gram(gram, unit @ x, **budget)

    def fixed(k):
        def code(x):
            if k == 0 or x @ x == 0:
                return np.zeros(K), support_bytes
            c = omp(x, n_nonzero_coefs=k)
            return c, support_bytes + 2 * np.count_nonzero(c)
        return code

    def tolerant(tol):
        allowed = tol ** 2 * samples

        def code(x):
            if x @ x <= allowed:
                return np.zeros(K), support_bytes
            c = omp(x, tol=allowed, norms_squared=np.array([x @ x]))
            return c, support_bytes + 2 * np.count_nonzero(c)
        return code

    return unit, fixed, tolerant


def bspline_rmse(path, coefficients_per_axis, dtype=np.float32):
    """Least-squares cubic B-spline per axis with uniform knots; RMSE in metres."""
    from scipy.interpolate import BSpline, make_lsq_spline

    t, P = path.t, path.positions
    n = int(max(4, min(coefficients_per_axis, len(t) - 1)))
    inner = np.linspace(t[0], t[-1], n - 2)[1:-1]
    knots = np.r_[[t[0]] * 4, inner, [t[-1]] * 4]
    spline = make_lsq_spline(t, P, knots, k=3)
    coefficients = spline.c.astype(dtype).astype(float)
    decoded = BSpline(knots, coefficients, 3)(t)
    return float(np.sqrt(np.mean(np.sum((decoded - P) ** 2, axis=1))))


# -- curves ---------------------------------------------------------------------------
def curve(points):
    """(bytes/s, rmse) points -> sorted arrays, keeping the lower envelope."""
    pts = sorted(points)
    rate = np.array([p[0] for p in pts])
    rmse = np.minimum.accumulate(np.array([p[1] for p in pts]))
    return rate, rmse


def at_rate(c, rate):
    """Best RMSE within ``rate`` bytes/s (log-log interpolation on the lower envelope).

    Above the curve's highest rate the method cannot use more bytes: its
    best is its last point. Below its lowest rate it cannot code at all: NaN.
    """
    rates, rmse = c
    if rate < rates[0] * (1 - 1e-9):
        return math.nan
    if rate >= rates[-1]:
        return float(rmse[-1])
    return float(np.exp(np.interp(np.log(rate), np.log(rates), np.log(np.maximum(rmse, 1e-9)))))


def stx_curve(path, dictionary, window=None):
    from stx.core.dictionary.skill import encode_path

    pts = []
    for tol in TOLERANCES_MM:
        skill = encode_path(path, dictionary, tol=tol / 1000, window=window)
        pts.append((skill.payload_bytes / path.duration, skill.stats["rmse"]))
    return curve(pts)


def baseline_curves(path, spec, pca_components, mbdl_components, durations=()):
    """Curves of the baselines: fixed budgets on ``spec``'s windows, and (``-rc``) stx's
    rate control by tolerance on every window duration in ``durations`` (lower envelope)."""
    from stx.core.dictionary.windows import WindowSpec

    out = {}
    specs = [WindowSpec(d, 0.0, spec.samples, spec.reference) for d in durations or
             (spec.duration,)]
    for name, coders, components in (("pca", pca_coders, pca_components),
                                     ("mbdl", omp_coders, mbdl_components)):
        atoms, fixed, tolerant = coders(components, spec.samples)
        codec = WindowCodec(atoms, spec)
        out[name] = curve([_rate(codec.run(path, fixed(k)), path)
                           for k in range(1, len(atoms) + 1)])
        points = []
        for s in specs:
            codec = WindowCodec(atoms, s)
            points += [_rate(codec.run(path, tolerant(t / 1000)), path) for t in TOLERANCES_MM]
        out[f"{name}-rc"] = curve(points)
    return out


def _rate(result, path):
    rmse, nbytes = result
    return nbytes / path.duration, rmse


def learn_baselines(X, n_components, seed):
    from sklearn.decomposition import PCA, MiniBatchDictionaryLearning

    pca = PCA(n_components=n_components, random_state=seed).fit(X)
    scale = float(np.sqrt(np.mean(X ** 2)))
    mbdl = MiniBatchDictionaryLearning(n_components=n_components, alpha=0.1, batch_size=256,
                                       max_iter=30, random_state=seed).fit(X / scale)
    return pca.components_, mbdl.components_ * scale


def evaluate(clips, dictionary, X, ratios=RATIOS, window=None, out=print):
    """Print the comparison for ``clips`` [(name, CartesianPath)]; returns per-clip results."""
    from stx.core.dictionary.windows import WindowSpec

    from stx.core.dictionary.skill import DEFAULT_WINDOW, WINDOW_CHOICES

    spec = WindowSpec(DEFAULT_WINDOW if window is None else window, 0.0,
                      dictionary.samples, dictionary.reference)
    durations = WINDOW_CHOICES if window is None else (window,)
    pca_c, mbdl_c = learn_baselines(X, dictionary.n_bases, 0)
    results = {}
    names = ["stx", "pca", "pca-rc", "mbdl", "mbdl-rc", "bspline", "bspline16"]
    for name, path in clips:
        curves = {"stx": stx_curve(path, dictionary, window)}
        curves.update(baseline_curves(path, spec, pca_c, mbdl_c, durations))
        table = {}
        for ratio in ratios:
            rate = RAW_RATE / ratio
            row = {m: at_rate(curves[m], rate) for m in curves}
            row["bspline"] = bspline_rmse(path, rate * path.duration / 12)
            row["bspline16"] = bspline_rmse(path, rate * path.duration / 6, np.float16)
            table[ratio] = row
        results[name] = table
        out(f"\n{name}: {path.duration:.1f} s, {len(path)} frames   RMSE (mm) at each compression")
        out("  ratio  B/s   " + " ".join(f"{m:>9}" for m in names))
        for ratio, row in table.items():
            out(f"  {ratio:>4}x {RAW_RATE / ratio:>5.0f}  " +
                " ".join(f"{1000 * row[m]:>9.3f}" if not math.isnan(row[m]) else f"{'-':>9}"
                         for m in names))
    return results


def window_study(clips, dictionary, ratios=RATIOS, out=print):
    """stx's RMSE with each fixed window duration and overlap, against its automatic choice.

    Justifies the defaults: no overlap (every shared sample is paid twice and
    buys nothing, because closed-loop windows already join without a jump),
    and the duration chosen per skill, since short windows reach the smallest
    errors and long ones spend the fewest bytes.
    """
    from stx.core.dictionary.skill import WINDOW_CHOICES, encode_path

    variants = [(d, 0.0) for d in WINDOW_CHOICES] + [(0.3, 0.075), (0.4, 0.1), (0.4, 0.2)]
    for name, path in clips:
        curves = {"auto": stx_curve(path, dictionary)}
        for duration, overlap in variants:
            pts = []
            for tol in TOLERANCES_MM:
                skill = encode_path(path, dictionary, tol=tol / 1000, window=duration,
                                    overlap=overlap)
                pts.append((skill.payload_bytes / path.duration, skill.stats["rmse"]))
            curves[f"{duration:g}/{overlap:g}"] = curve(pts)
        out(f"\n{name}: stx RMSE (mm) by window duration / overlap (s)")
        out("  ratio " + " ".join(f"{k:>9}" for k in curves))
        for ratio in ratios:
            out(f"  {ratio:>4}x " + " ".join(
                f"{1000 * at_rate(c, RAW_RATE / ratio):>9.3f}"
                if not math.isnan(at_rate(c, RAW_RATE / ratio)) else f"{'-':>9}"
                for c in curves.values()))


def peak_acceleration(path) -> float:
    """99th percentile of the path's acceleration magnitude, m/s^2 (central differences)."""
    v = np.gradient(path.positions, path.t, axis=0)
    return float(np.percentile(np.linalg.norm(np.gradient(v, path.t, axis=0), axis=1), 99))


def smoothness_study(clips, dictionary, tol_mm=1.0, out=print):
    """At the transfer's budget: bytes/s, RMSE and how much the decoded path's
    accelerations exceed the source's, by window duration / overlap.

    Closed-loop windows join without a jump in position, but each decoded
    window's velocity and acceleration start afresh: at every join the
    decoded path has a small kink. A stored skill does not mind; a robot
    following the decoded path must slow down for each kink (its jerk and
    acceleration limits). Overlapping windows are cross-faded and join smoothly.
    """
    from stx.core.dictionary.skill import decode_skill, encode_path

    variants = [(0.3, 0.0), (0.5, 0.0), (0.3, 0.15), (0.4, 0.2), (0.5, 0.25)]
    out(f"\nsmoothness at {tol_mm:g} mm: decoded path's p99 acceleration / the source's "
        "(1 = as smooth), RMSE mm, bytes/s")
    out("  clip     " + " ".join(f"{f'{d:g}/{o:g}':>22}" for d, o in variants))
    for name, path in clips:
        source = peak_acceleration(path)
        cells = []
        for duration, overlap in variants:
            skill = encode_path(path, dictionary, tol=tol_mm / 1000, window=duration,
                                overlap=overlap)
            decoded = decode_skill(skill, dictionary)
            cells.append(f"{peak_acceleration(decoded) / source:6.2f} {1000 * skill.stats['rmse']:6.3f}"
                         f" {skill.payload_bytes / path.duration:7.0f}")
        out(f"  {name:8s} " + " ".join(f"{c:>22}" for c in cells))


def verdict(results, out=print):
    """Check the targets; returns True when every one is met."""
    ok = True
    for name, table in results.items():
        for ratio, row in table.items():
            for peer in ("pca", "mbdl"):
                if not math.isnan(row[peer]) and not math.isnan(row["stx"]) \
                        and row["stx"] >= row[peer]:
                    out(f"  target missed: {name} at {ratio}x, stx {1000 * row['stx']:.3f} mm "
                        f">= {peer} {1000 * row[peer]:.3f} mm")
                    ok = False
        if 10 in table and not table[10]["stx"] < table[10]["bspline"]:
            out(f"  target missed: {name} at 10x, stx {1000 * table[10]['stx']:.3f} mm >= "
                f"B-spline {1000 * table[10]['bspline']:.3f} mm")
            ok = False
    out("all targets met" if ok else "some targets missed (above)")
    return ok


def load_clips(raw=False, quick=False):
    """(name, path) for every CMU clip, through the registry's readers."""
    from stx.plugins.registry import load_registry

    registry = load_registry()
    clips = []
    for amc in sorted(CMU.glob("*.amc")):
        asf = CMU / f"{amc.stem.split('_')[0]}.asf"
        options = {"asf": asf}
        if raw:
            options["raw"] = True
        recording = registry.reader_for(amc, platform_name="human").read(amc, **options)
        path = recording.path
        if quick:
            path = path.resampled(path.t[path.t <= path.t[0] + 10.0])
        clips.append((amc.stem, path))
    return registry.platform("human"), clips


def main(argv=None):
    from stx.core.dictionary.learning import learning_params, training_windows
    from stx.core.dictionary.store import load_or_learn

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--raw", action="store_true", help="code the unfiltered paths")
    parser.add_argument("--quick", action="store_true", help="first 10 s of each clip")
    parser.add_argument("--window", type=float, default=None, help="window duration, s")
    parser.add_argument("--store", default=None, help="dictionary store (default $STX_HOME)")
    parser.add_argument("--windows", action="store_true",
                        help="instead: stx by window duration and overlap (requirement 1)")
    parser.add_argument("--smoothness", action="store_true",
                        help="instead: only the smoothness of decoded paths by window choice")
    args = parser.parse_args(argv)
    try:
        human, clips = load_clips(args.raw, args.quick)
    except Exception as exc:  # the human platform comes from another part of stx
        print(f"cannot read the CMU clips through the registry: {type(exc).__name__}: {exc}")
        return 2
    started = time.perf_counter()
    dictionary = load_or_learn(human, args.store)
    X = training_windows(human, learning_params(**dictionary.params))
    print(f"human dictionary {dictionary.id}: {dictionary.n_bases} bases, {len(X)} training "
          f"windows ({time.perf_counter() - started:.1f} s to load or learn)")
    if args.smoothness:
        from stx.adapters.human.demo import builtin_demonstration

        smoothness_study(clips + [("demo", builtin_demonstration().path)], dictionary)
        return 0
    if args.windows:
        window_study(clips, dictionary)
        smoothness_study(clips, dictionary)
        return 0
    results = evaluate(clips, dictionary, X, window=args.window)
    return 0 if verdict(results) else 1


if __name__ == "__main__":
    sys.exit(main())
