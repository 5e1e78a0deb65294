"""``stx learn``: learn (or find) a platform's motion dictionary."""

import click

from ..common import echo_json, make_platform, param_option, plot_path
from ._dictionary_options import learning_options, obtain_dictionary, store_option


@click.command(name="learn")
@click.option("--platform", "platform_name", required=True, help="Platform to learn for.")
@learning_options
@store_option
@click.option("--json", "as_json", is_flag=True, help="One JSON object on stdout.")
@click.option("--plot", type=click.Path(dir_okay=False), callback=plot_path, default=None,
              help="Draw the bases and the coding error distribution to FILE.png.")
@param_option
def command(platform_name, trajectories, bases, seed, store, as_json, plot, params):
    """Learn PLATFORM's dictionary of motion bases from its potential trajectories.

    A sparse autoencoder (thesis 3.3) learns K bases from N random smooth
    motions of the platform; each basis becomes a DMP. The dictionary is
    stored under --store (default $STX_HOME) keyed by the platform's
    definition and the parameters, so it is learned once.
    """
    import numpy as np

    plat = make_platform(platform_name, params)
    dictionary, path, learned = obtain_dictionary(plat, store, trajectories, bases, seed,
                                                  quiet=as_json)
    stats = dictionary.stats
    out = {"platform": plat.name, "dictionary_id": dictionary.id, "path": str(path),
           "learned": learned, "n_bases": dictionary.n_bases, "samples": dictionary.samples,
           "trajectories": dictionary.params.get("n_trajectories"), "seed": seed,
           "training_seconds": stats.get("training_seconds"),
           "iterations": stats.get("iterations"),
           "training_rms": stats.get("training_rms")}
    if plot:
        from stx.core.dictionary.coding import SparseCoder
        from stx.core.dictionary.learning import learning_params, training_windows
        from stx.core.dictionary.plots import plot_dictionary
        from stx.core.dictionary.skill import DEFAULT_TOLERANCE

        check = learning_params(**{**dictionary.params, "n_trajectories": min(trajectories, 1000),
                                   "seed": seed + 1})
        X = training_windows(plat, check)
        coder = SparseCoder(dictionary.atoms)
        codes = coder.code_all(X, tol=DEFAULT_TOLERANCE)
        errors = np.sqrt(np.mean(((X - codes @ dictionary.atoms) ** 2).reshape(len(X), -1, 3)
                                 .sum(axis=2), axis=1))
        windows = (f"{len(X)} held-out windows, one from each of {len(X)} new potential\n"
                   f"trajectories (seed {seed + 1}; training: seed {seed}), coded to "
                   f"{1000 * DEFAULT_TOLERANCE:g} mm RMS")
        plot_dictionary(dictionary, errors, plot, windows=windows, tolerance_m=DEFAULT_TOLERANCE)
        out["plot"] = plot
    if as_json:
        echo_json(out)
        return
    verb = "learned" if learned else "found"
    click.echo(f"{verb} dictionary {dictionary.id} for {plat.name}: {dictionary.n_bases} bases "
               f"of {dictionary.samples} samples, from {out['trajectories']} potential "
               f"trajectories (seed {seed})")
    if out["training_seconds"] is not None:
        click.echo(f"  training {out['training_seconds']:.1f} s, {out['iterations']} iterations, "
                   f"autoencoder RMS {1000 * out['training_rms']:.2f} mm")
    click.echo(f"  stored in {path}")
