"""Learning a dictionary from 10,000 potential trajectories: time, and how well it codes.

Run: ``.venv/bin/python benchmarks/bench_learn.py [--platform human] [--repeats 3]``

1. Time: sampling the platform's 10,000 potential trajectories and their
   training windows, then fitting the sparse autoencoder (25 bases, the
   defaults of ``stx learn``), median of ``--repeats`` runs. Target: at most
   60 s. PCA and MiniBatchDictionaryLearning fitted on the same windows are
   timed alongside for scale.
2. Held-out quality: 2,000 windows of *other* potential trajectories (seed
   1) coded by the Lasso at 1 mm tolerance on each dictionary: stored bytes
   per window and RMS error. This is how the autoencoder's settings were
   chosen, on the platform's own trajectories rather than on test clips:
   the default (a start at the principal-component autoencoder, 400
   L-BFGS iterations) against a random start and a longer run.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))


def held_out_quality(atoms, X, tol=0.001):
    from stx.core.dictionary.coding import SparseCoder

    coder = SparseCoder(atoms)
    codes = coder.code_all(X, tol=tol).astype(np.float16).astype(float)
    residual = (X - codes @ atoms).reshape(len(X), -1, 3)
    rms = np.sqrt(np.mean(np.sum(residual ** 2, axis=2)))
    bytes_per_window = len(atoms) / 8 + 2 * np.count_nonzero(codes) / len(X)
    return bytes_per_window, rms


def main(argv=None):
    from sklearn.decomposition import PCA, MiniBatchDictionaryLearning

    from stx.core.dictionary.autoencoder import SparseAutoencoder
    from stx.core.dictionary.learning import learn_dictionary, learning_params, training_windows
    from stx.plugins.registry import load_registry

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--platform", default="human")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    platform = load_registry().platform(args.platform)
    params = learning_params()
    print(f"platform {platform.name}: {params['n_trajectories']} potential trajectories, "
          f"{params['n_bases']} bases, {params['samples']} samples per window")

    times = []
    for _ in range(args.repeats):
        start = time.perf_counter()
        dictionary = learn_dictionary(platform)
        times.append(time.perf_counter() - start)
    stats = dictionary.stats
    X = training_windows(platform, params)
    timings = {}
    for name, fit in (("PCA", lambda: PCA(params["n_bases"]).fit(X)),
                      ("MiniBatchDictionaryLearning", lambda: MiniBatchDictionaryLearning(
                          params["n_bases"], alpha=0.1, batch_size=256, max_iter=30,
                          random_state=0).fit(X / np.sqrt(np.mean(X ** 2))))):
        runs = []
        for _ in range(args.repeats):
            start = time.perf_counter()
            fit()
            runs.append(time.perf_counter() - start)
        timings[name] = statistics.median(runs)
    median = statistics.median(times)
    print(f"\n{'learning (sample + fit)':<34} median {median:6.1f} s over {len(times)} runs "
          f"(last: sampling {stats['sampling_seconds']:.1f} s, autoencoder "
          f"{stats['training_seconds']:.1f} s, {stats['iterations']} iterations)")
    for name, seconds in timings.items():
        print(f"{name + ' fit, same windows':<34} median {seconds:6.1f} s")
    print(f"target <= 60 s: {'met' if median <= 60 else 'NOT met'}")

    held_out = training_windows(platform, learning_params(n_trajectories=2000, seed=1))
    print(f"\nheld-out windows: {len(held_out)} (seed 1); Lasso at 1 mm per window")
    print(f"{'dictionary':<44} {'bytes/window':>12} {'RMS mm':>8}")
    candidates = {"stx default (start at PCA, 400 iterations)": dictionary.components}
    for label, kwargs in (("autoencoder, random start, 400 iterations", dict(init="random")),
                          ("autoencoder, start at PCA, 1500 iterations", dict(max_iter=1500))):
        sae = SparseAutoencoder(params["n_bases"], sparsity=params["sparsity"],
                                beta=params["beta"], weight_decay=params["weight_decay"],
                                random_state=0, **{"init": "pca", "init_gain": 0.2,
                                                   "max_iter": 400, **kwargs}).fit(X)
        components = sae.components_.copy()
        components[:, :3] = 0.0
        candidates[label] = components
    candidates["PCA components"] = PCA(params["n_bases"]).fit(X).components_
    for label, atoms in candidates.items():
        b, rms = held_out_quality(atoms, held_out)
        print(f"{label:<44} {b:>12.1f} {1000 * rms:>8.3f}")
    unit = dictionary.components / np.linalg.norm(dictionary.components, axis=1, keepdims=True)
    similarity = np.abs(np.sum(unit * candidates["PCA components"], axis=1))
    print(f"\nthe default's bases against the principal components: |cos| from "
          f"{similarity.min():.4f} to {similarity.max():.4f} (basis k against component k);")
    print("started there, 400 iterations of the autoencoder's cost barely move them")
    return 0 if median <= 60 else 1


if __name__ == "__main__":
    sys.exit(main())
