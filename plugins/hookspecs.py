"""Hook specifications of stx: what a plugin can provide.

A plugin is a module (or object) with functions named like these hooks and
decorated with :data:`stx.plugins.hookimpl`. Third-party packages expose
their plugin module in the ``stx`` entry-point group::

    [project.entry-points.stx]
    ur5 = "stx_ur5.plugin"

Every hook is documented in docs/plugins.md; tests/test_hook_docs.py fails
when a hook here lacks a docstring, an entry there, or a test.
"""

from __future__ import annotations

import pluggy

hookspec = pluggy.HookspecMarker("stx")


# -- platforms -------------------------------------------------------------

@hookspec
def stx_platforms():
    """Return the platform classes this plugin provides (a list).

    Each class carries its own registry data as class attributes:

    * ``name`` (str): the platform's name, lower case (``"ur5"``);
    * ``aliases`` (tuple of str): other names it answers to;
    * ``joint_names`` (tuple of str): joint order of its joint vectors;
    * ``description`` (str): one line for ``stx platforms``.

    Calling the class with no arguments gives the default model; keyword
    arguments set its parameters. Instances satisfy
    :class:`stx.core.interfaces.Skeleton` (check with
    :func:`stx.plugins.testing.check_skeleton`). Two plugins that return the
    same name or alias are an error naming both distributions.
    """


# -- sources ---------------------------------------------------------------

@hookspec
def stx_readers():
    """Return the reader classes this plugin provides (a list).

    A reader turns one file format into a :class:`stx.core.Recording` (see
    :class:`stx.core.interfaces.Reader`). Class attributes: ``name`` (format
    name, unique), ``platform_name`` (the platform whose motion the files
    hold), ``extensions`` (usual suffixes, a hint). Instances (built with no
    arguments) implement ``claims(path, head)``, deciding by the file's first
    4096 bytes whether it is theirs, and ``read(path, platform=None,
    **options)``. When several readers claim a file, one whose extensions
    match wins; two that still tie are an error naming both.
    """


# -- controllers -------------------------------------------------------------

@hookspec
def stx_controllers():
    """Return the controller classes this plugin provides (a list).

    A controller drives one platform (see
    :class:`stx.core.interfaces.Controller`). Class attributes:
    ``platform_name`` (the platform it drives; one controller per platform)
    and ``formats`` (output suffixes it writes). Built as ``cls(platform)``
    with a platform instance; ``solve`` turns a Cartesian path into a joint
    trajectory, ``write`` writes the platform's program, ``read`` reads it
    back (``stx verify`` checks what ``read`` returns).
    """


# -- registration ------------------------------------------------------------

@hookspec
def stx_registration_pairs():
    """Return the registration pairs this plugin declares (a list).

    Each item is a tuple ``(source, target)`` or ``(source, target,
    motions)``: two platform names (or aliases) and, optionally, the names
    of the standard motions to match (default: every motion both platforms
    have, see :mod:`stx.core.registration.motions`). A pair is an edge of the
    registration graph: ``stx chain`` and the transfer pipeline register
    its two platforms' workspaces on first use (initial guess from the
    matched standard motions, then Scale-ICP), cache the result under
    ``$STX_HOME`` and compose such edges into chains, so a platform needs a
    pair with only one platform already in the graph. The built-in pair is
    ``("motoman", "baxter")``; the human platform declares
    ``("human", "baxter", ("sweep", "reach"))``. Declaring a pair another plugin declares with
    other motions is an error naming both distributions.
    """
