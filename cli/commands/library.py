"""``stx library``: a directory of skills sharing one dictionary."""

import click

from ..common import echo_json
from ._dictionary_options import store_option


@click.group(name="library")
def command():
    """A skill library: DIR/dictionary.npz and DIR/*.stx (thesis 5.5)."""


@command.command(name="stats")
@click.argument("directory", metavar="DIR", type=click.Path(exists=True, file_okay=False))
@click.option("--json", "as_json", is_flag=True, help="One JSON object on stdout.")
def stats(directory, as_json):
    """Size of the library against the raw trajectories, in bytes.

    Library = the dictionary's bases (float64) + every skill's stored
    numbers (n1 x n2 + n1 x N in the thesis); raw = float32 x, y, z of every
    frame of every skill (n2 x N).
    """
    from stx.core.dictionary.library import library_stats

    report = library_stats(directory)
    if as_json:
        echo_json(report)
        return
    click.echo(f"{directory}: dictionary {report['dictionary_id']} ({report['platform']}, "
               f"{report['n_bases']} bases of {report['basis_samples']} samples), "
               f"{report['skills']} skills, {report['frames']} frames")
    click.echo(f"  dictionary {report['dictionary_bytes']} B + skills {report['skills_bytes']} B "
               f"= {report['library_bytes']} B, against raw {report['raw_bytes']} B"
               + (f" ({report['ratio']:.1f}x smaller)" if report["ratio"] else ""))
    click.echo(f"  on disk: dictionary file {report['dictionary_file_bytes']} B, skill files "
               f"{report['skills_file_bytes']} B")
    for row in report["per_skill"]:
        click.echo(f"  {row['skill']}: {row['frames']} frames, {row['nnz']} weights, "
                   f"{row['bytes']} B (raw {row['raw_bytes']} B)")


@command.command(name="add")
@click.argument("directory", metavar="DIR", type=click.Path(file_okay=False))
@click.argument("skills", metavar="SKILL...", nargs=-1, required=True,
                type=click.Path(exists=True, dir_okay=False))
@click.option("--dictionary", "dictionary_file", type=click.Path(exists=True, dir_okay=False),
              default=None, help="Dictionary file (default: found by the skill's id in the store).")
@click.option("--replace", is_flag=True,
              help="Replace a different skill of the same name already in the library.")
@store_option
@click.option("--json", "as_json", is_flag=True,
              help='One JSON object on stdout: {"library": DIR, "skills": [{"file", "action"}]}.')
def add(directory, skills, dictionary_file, replace, store, as_json):
    """Copy SKILL files into the library DIR (the first brings its dictionary).

    Each lands as DIR/NAME.stx. Every skill is checked first; on any error
    nothing is changed. A skill identical to the library's copy is left as it
    is ("unchanged"); a different one of the same name needs --replace.
    """
    import os

    from stx.core.dictionary.library import add_skills
    from stx.core.dictionary.model import MotionDictionary
    from stx.core.dictionary.store import LIBRARY_DICTIONARY, find_dictionary

    def find(dictionary_id, skill_path):
        return find_dictionary(dictionary_id, store, also=[
            os.path.join(directory, LIBRARY_DICTIONARY),
            os.path.dirname(os.path.abspath(skill_path))])

    dictionary = MotionDictionary.load(dictionary_file) if dictionary_file else None
    done = add_skills(directory, skills, dictionary=dictionary, find=find, replace=replace)
    if as_json:
        from ..common import echo_json

        echo_json({"library": directory, "skills": [{"file": str(target), "action": action}
                                                    for target, action in done]})
        return
    for target, action in done:
        click.echo(f"{action} {target}")
