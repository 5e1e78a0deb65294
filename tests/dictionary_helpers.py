"""Small dictionaries and paths shared by the dictionary tests (kept fast on purpose)."""

from functools import lru_cache

import numpy as np

from stx.adapters.motoman import MotomanHP3JC
from stx.core.dictionary.learning import learn_dictionary
from stx.core.path import CartesianPath

SMALL = dict(n_trajectories=400, n_bases=25, max_iter=60, seed=0)


@lru_cache(maxsize=None)
def small_dictionary(**overrides):
    """A motoman dictionary from 400 potential trajectories (about a second to learn)."""
    return learn_dictionary(MotomanHP3JC(), **{**SMALL, **overrides})


def robot_path(seconds=3.0, rate=100.0, seed=5):
    """A smooth motoman tool path: one potential trajectory, time-stamped."""
    robot = MotomanHP3JC()
    n = int(round(seconds * rate)) + 1
    positions = robot.potential_trajectories(1, n, seed=seed)[0]
    return CartesianPath(np.arange(n) / rate, positions, frame=robot.name)


def reach_path(n=241, duration=2.0):
    """A minimum-jerk reach with a bow and an arch, metres, 120 Hz."""
    t = np.linspace(0.0, duration, n)
    s = 10 * (t / duration) ** 3 - 15 * (t / duration) ** 4 + 6 * (t / duration) ** 5
    p = np.stack([0.4 + 0.3 * s, 0.15 * s + 0.05 * np.sin(np.pi * s),
                  0.2 + 0.02 * s + 0.08 * np.sin(np.pi * s)], axis=1)
    return CartesianPath(t, p, frame="motoman")
