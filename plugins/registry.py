"""The plugin registry: pluggy assembles built-in and third-party plugins.

Callers use :class:`Registry`, never ``pm.hook.*`` directly. Loading is
explicit (:func:`load_registry`), not at import time, so ``stx --help`` stays
fast and tests can build registries of their own.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import os
import warnings
from dataclasses import dataclass
from typing import Iterable

import pluggy

from stx.core.errors import InputError, PluginError

from . import hookspecs
from .builtin import BUILTIN_PLUGINS

PROJECT = "stx"
ENTRY_POINT_GROUP = "stx"
DISABLE_AUTOLOAD_ENV = "STX_DISABLE_PLUGIN_AUTOLOAD"
BUILTIN_DISTRIBUTION = "stx"


class PluginWarning(UserWarning):
    """A plugin could not be loaded; the other plugins keep working."""


@dataclass(frozen=True)
class PlatformInfo:
    """A platform as the registry knows it."""

    name: str
    aliases: tuple
    cls: type
    distribution: str
    plugin: str

    @property
    def joint_names(self) -> tuple:
        return tuple(self.cls.joint_names)

    @property
    def description(self) -> str:
        return getattr(self.cls, "description", "")


class Registry:
    """What the loaded plugins provide.

    Parameters
    ----------
    manager : pluggy.PluginManager
        With :mod:`stx.plugins.hookspecs` added and plugins registered.
    distributions : dict
        Plugin name (as registered) to the name of the distribution providing it.
    """

    def __init__(self, manager: pluggy.PluginManager, distributions: dict):
        self.manager = manager
        self.distributions = dict(distributions)
        self._platforms = None

    def _results(self, hook_name: str) -> Iterable[tuple[str, list]]:
        """(plugin name, result) of each implementation of a hook, in registration order."""
        hook = getattr(self.manager.hook, hook_name)
        for impl in hook.get_hookimpls():  # registration order (pluggy *calls* them LIFO)
            result = impl.function()
            if result is not None:
                yield impl.plugin_name, result

    # -- platforms ----------------------------------------------------------
    def _collect_platforms(self) -> dict:
        table: dict[str, PlatformInfo] = {}
        for plugin, classes in self._results("stx_platforms"):
            dist = self.distributions.get(plugin, plugin)
            for cls in classes:
                name = getattr(cls, "name", None)
                if not isinstance(cls, type) or not isinstance(name, str) or not name:
                    raise PluginError(f"plugin {plugin!r} ({dist}) returned {cls!r} from "
                                      "stx_platforms, which is not a class with a name")
                info = PlatformInfo(name, tuple(getattr(cls, "aliases", ())), cls, dist, plugin)
                for key in (info.name,) + info.aliases:
                    if key in table:
                        other = table[key]
                        raise PluginError(
                            f"platform name {key!r} is registered twice: by {other.distribution} "
                            f"(plugin {other.plugin!r}) and by {dist} (plugin {plugin!r})")
                    table[key] = info
        return table

    def _platform_table(self) -> dict:
        if self._platforms is None:
            self._platforms = self._collect_platforms()
        return self._platforms

    def platforms(self) -> list[PlatformInfo]:
        """Every platform once, in registration order."""
        seen, out = set(), []
        for info in self._platform_table().values():
            if info.name not in seen:
                seen.add(info.name)
                out.append(info)
        return out

    def platform_info(self, name: str) -> PlatformInfo:
        table = self._platform_table()
        try:
            return table[name.lower()]
        except KeyError:
            known = ", ".join(sorted(i.name for i in self.platforms()))
            raise InputError(f"unknown platform {name!r}; known platforms: {known}") from None

    def platform(self, name: str, **parameters):
        """An instance of the platform called ``name`` (or an alias), with ``parameters``."""
        return self.platform_info(name).cls(**parameters)


def _register_builtins(pm: pluggy.PluginManager, distributions: dict) -> None:
    for name, module_path in BUILTIN_PLUGINS:
        pm.register(importlib.import_module(module_path), name=name)
        distributions[name] = BUILTIN_DISTRIBUTION


def _load_entry_points(pm: pluggy.PluginManager, distributions: dict) -> None:
    for ep in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP):
        dist = ep.dist.name if ep.dist is not None else "unknown distribution"
        if pm.is_blocked(ep.name) or pm.has_plugin(ep.name):
            if distributions.get(ep.name) not in (None, dist):
                raise PluginError(f"plugin name {ep.name!r} is used by both "
                                  f"{distributions[ep.name]} and {dist}")
            continue
        try:
            plugin = ep.load()
        except Exception as exc:  # any failure of third-party code: warn, keep going
            warnings.warn(f"stx plugin {ep.name!r} from {dist} failed to load and is skipped: "
                          f"{type(exc).__name__}: {exc}", PluginWarning, stacklevel=2)
            continue
        pm.register(plugin, name=ep.name)
        distributions[ep.name] = dist


def load_registry(autoload: bool | None = None, plugins: Iterable = ()) -> Registry:
    """Build a registry: built-in plugins, then entry-point plugins, then ``plugins``.

    Parameters
    ----------
    autoload : bool, optional
        Load the ``stx`` entry-point group; by default yes unless
        ``STX_DISABLE_PLUGIN_AUTOLOAD`` is set to a non-empty value.
    plugins : iterable of (name, module-or-object)
        Extra plugins registered directly (scripts, tests).
    """
    pm = pluggy.PluginManager(PROJECT)
    pm.add_hookspecs(hookspecs)
    distributions: dict[str, str] = {}
    _register_builtins(pm, distributions)
    if autoload is None:
        autoload = not os.environ.get(DISABLE_AUTOLOAD_ENV)
    if autoload:
        _load_entry_points(pm, distributions)
    for name, plugin in plugins:
        pm.register(plugin, name=name)
        distributions[name] = getattr(plugin, "__stx_distribution__", name)
    pm.check_pending()
    return Registry(pm, distributions)
