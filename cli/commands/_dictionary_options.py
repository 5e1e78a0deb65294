"""Options and helpers shared by learn, encode, decode and library (not a command)."""

import sys

import click

from ..common import MAX_TRAJECTORIES, nonempty_path

store_option = click.option(
    "--store", type=click.Path(file_okay=False), default=None, callback=nonempty_path,
    help="Store directory for dictionaries (default $STX_HOME, else ~/.cache/stx).")


def learning_options(function):
    """--trajectories, --bases, --seed: which dictionary of the platform."""
    function = click.option("--seed", type=click.IntRange(0, 2 ** 32 - 1), default=0,
                            show_default=True,
                            help="Random seed of the potential trajectories and the "
                                 "weights.")(function)
    function = click.option("--bases", type=click.IntRange(1, 255), default=25, show_default=True,
                            help="Number of bases K.")(function)
    function = click.option("--trajectories", type=click.IntRange(2, MAX_TRAJECTORIES),
                            default=10000,
                            show_default=True,
                            help="Potential trajectories to learn from.")(function)
    return function


def obtain_dictionary(platform, store, trajectories, bases, seed, quiet=False):
    """The platform's dictionary from the store, learned (with a progress bar) if missing."""
    from stx.core.dictionary.learning import learning_params
    from stx.core.dictionary.model import MotionDictionary
    from stx.core.dictionary.store import dictionary_path, load_or_learn
    from stx.core.errors import InputError

    params = learning_params(n_trajectories=trajectories, n_bases=bases, seed=seed)
    path = dictionary_path(platform, params, store)
    if path.is_file():
        try:
            return MotionDictionary.load(path), path, False
        except InputError:
            pass  # unreadable: load_or_learn warns and learns it again
    with click.progressbar(length=params["max_iter"], file=sys.stderr,
                           label=f"learning {platform.name} dictionary",
                           hidden=quiet) as bar:
        def progress(done, total):
            bar.update(max(done - bar.pos, 0))

        dictionary = load_or_learn(platform, store, trajectories, bases, seed, progress=progress)
    return dictionary, path, True


def parse_point(text, hint):
    """'X,Y,Z' metres -> list of 3 floats (usage error otherwise)."""
    from ..common import parse_floats

    return None if text is None else parse_floats([text], 3, hint.lstrip("-"), hint)
