"""``stx platforms``: list every platform the installed plugins provide."""

import click

from ..common import echo_json, registry


@click.command(name="platforms")
@click.option("--json", "as_json", is_flag=True, help="One JSON object on stdout.")
def command(as_json):
    """List platforms: name, aliases, joints, the distribution providing each, the
    program files it runs and its parameters with their defaults."""
    reg = registry()
    infos = reg.platforms()
    parameters = {i.name: _defaults(reg, i.name) for i in infos}
    if as_json:
        echo_json({"platforms": [
            {"name": i.name, "aliases": list(i.aliases), "joints": list(i.joint_names),
             "dof": len(i.joint_names), "description": i.description,
             "distribution": i.distribution, "programs": list(reg.program_formats(i.name)),
             "parameters": parameters[i.name]}
            for i in infos]})
        return
    for i in infos:
        aliases = f" (alias {', '.join(i.aliases)})" if i.aliases else ""
        click.echo(f"{i.name}{aliases}: {len(i.joint_names)} joints "
                   f"{','.join(i.joint_names)} [{i.distribution}]")
        if i.description:
            click.echo(f"    {i.description}")
        formats = reg.program_formats(i.name)
        click.echo(f"    programs: {' '.join(formats)}" if formats else "    runs no programs")
        if parameters[i.name]:
            given = ", ".join(f"{k}={v}" for k, v in parameters[i.name].items())
            click.echo(f"    parameters (-p, --to-param, --from-param): {given}")


def _defaults(reg, name) -> dict:
    """The platform's parameters and their default values ({} when it has none, or
    none that build it alone)."""
    try:
        return dict(reg.platform(name).parameters)
    except Exception:  # a plugin's platform that needs a parameter (a URDF file) to exist
        return {}
