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
        self._cache: dict[str, dict] = {}
        self._urdf_files: dict[tuple, str] = {}  # (file, tip) -> its platform's name

    def _results(self, hook_name: str) -> Iterable[tuple[str, list]]:
        """(plugin name, result) of each implementation of a hook, in registration order."""
        hook = getattr(self.manager.hook, hook_name)
        for impl in hook.get_hookimpls():  # registration order (pluggy *calls* them LIFO)
            result = impl.function()
            if result is not None:
                yield impl.plugin_name, result

    def _collect(self, hook_name: str, key_attr: str, what: str) -> dict:
        """Key -> (class, distribution, plugin) over every implementation; duplicates are errors."""
        table: dict[str, tuple] = {}
        for plugin, classes in self._results(hook_name):
            dist = self.distributions.get(plugin, plugin)
            for cls in classes:
                key = getattr(cls, key_attr, None)
                if not isinstance(cls, type) or not isinstance(key, str) or not key:
                    raise PluginError(f"plugin {plugin!r} ({dist}) returned {cls!r} from "
                                      f"{hook_name}, which is not a class with a {key_attr}")
                keys = (key,) + tuple(getattr(cls, "aliases", ())) if what == "platform" else (key,)
                for k in keys:
                    if k in table:
                        _, other_dist, other_plugin = table[k]
                        raise PluginError(
                            f"{what} name {k!r} is registered twice: by {other_dist} "
                            f"(plugin {other_plugin!r}) and by {dist} (plugin {plugin!r})")
                    table[k] = (cls, dist, plugin)
        return table

    def _table(self, hook_name: str, key_attr: str, what: str) -> dict:
        if hook_name not in self._cache:
            self._cache[hook_name] = self._collect(hook_name, key_attr, what)
        return self._cache[hook_name]

    # -- platforms ----------------------------------------------------------
    def _platform_table(self) -> dict:
        return {k: PlatformInfo(cls.name, tuple(getattr(cls, "aliases", ())), cls, dist, plugin)
                for k, (cls, dist, plugin) in self._table("stx_platforms", "name", "platform").items()}

    def platforms(self) -> list[PlatformInfo]:
        """Every platform once, in registration order."""
        seen, out = set(), []
        for info in self._platform_table().values():
            if info.name not in seen:
                seen.add(info.name)
                out.append(info)
        return out

    def platform_info(self, name: str) -> PlatformInfo:
        """The platform called ``name`` (or an alias); a URDF file's name
        (``PATH.urdf[#TIP]``) becomes a platform on first use (:mod:`.urdf`)."""
        if isinstance(name, os.PathLike):  # a URDF file given as a Path
            name = os.fspath(name)
        if not isinstance(name, str):
            raise InputError(f"a platform is named by a string (or a URDF file's path), got "
                             f"{name!r}")
        table = self._platform_table()
        try:
            return table[name.lower()]
        except KeyError:
            pass
        from .urdf import is_urdf_name

        if is_urdf_name(name):
            platform_name = self._urdf_platform(name)
            return self._platform_table()[platform_name]
        known = ", ".join(sorted(i.name for i in self.platforms()))
        raise InputError(f"unknown platform {name!r}; known platforms: {known}")

    def _urdf_platform(self, name: str) -> str:
        """The platform name of the URDF file ``name``, registering its plugin once."""
        from .urdf import split_name, urdf_plugin

        file, tip = split_name(name)
        key = (str(file), tip)
        if key not in self._urdf_files:
            plugin = urdf_plugin(file, tip, taken=set(self._platform_table()))
            self.manager.register(plugin, name=f"urdf:{file}#{tip or ''}")
            self.distributions[f"urdf:{file}#{tip or ''}"] = f"URDF {file.name}"
            self._cache.clear()  # the tables now hold the new platform and its pair
            self._urdf_files[key] = plugin.platform_name
        return self._urdf_files[key]

    def platform(self, name: str, **parameters):
        """An instance of the platform called ``name`` (or an alias), with ``parameters``."""
        return self.platform_info(name).cls(**parameters)

    # -- readers ------------------------------------------------------------
    def readers(self) -> list:
        """Reader classes, in registration order, then one for the programs of each
        platform the generic controller drives (:mod:`stx.adapters.generic.readers`)."""
        own = [cls for cls, _, _ in self._table("stx_readers", "name", "reader").values()]
        if "program readers" not in self._cache:
            generic = [info.cls for info in self.platforms() if self._generic(info.cls)]
            if generic:
                from stx.adapters.generic.readers import program_reader

                generic = [program_reader(cls) for cls in generic]
            self._cache["program readers"] = generic
        return own + self._cache["program readers"]

    def reader_for(self, path, platform_name: str | None = None, format: str | None = None):
        """A reader instance for the file at ``path``, chosen by content.

        ``format`` forces a reader by name; ``platform_name`` keeps only
        readers of that platform. Raises InputError when no reader claims the
        file, and PluginError when two claim it equally.
        """
        from pathlib import Path

        path = Path(path)
        candidates = self.readers()
        if platform_name is not None:
            name = self.platform_info(platform_name).name
            others = {c.name: c.platform_name for c in candidates if c.platform_name != name}
            candidates = [c for c in candidates if c.platform_name == name]
        if format is not None:
            match = [c for c in candidates if c.name == format]
            if not match:
                if platform_name is not None and format in others:
                    raise InputError(f"format {format!r} is a {others[format]} program's, not "
                                     f"a {name} recording's", source=path)
                known = ", ".join(sorted(c.name for c in candidates))
                raise InputError(f"unknown format {format!r}; known formats: {known}")
            return match[0]()
        with open(path, "rb") as handle:
            head = handle.read(4096)
        if not head:
            raise InputError("the file is empty", source=path)
        claiming = [c() for c in candidates]
        claiming = [r for r in claiming if r.claims(path, head)]
        if len(claiming) > 1:
            by_suffix = [r for r in claiming if path.suffix.lower() in r.extensions]
            claiming = by_suffix or claiming
        if not claiming:
            which = f" of platform {platform_name!r}" if platform_name else ""
            known = "; ".join(f"{c.name} ({', '.join(c.extensions)})" for c in candidates)
            raise InputError(f"no reader{which} recognizes this file's content; they read: "
                             f"{known or 'nothing'}", source=path)
        if len(claiming) > 1:
            names = " and ".join(repr(r.name) for r in claiming)
            raise PluginError(f"{path}: readers {names} both claim this file; choose one by format")
        return claiming[0]

    # -- controllers --------------------------------------------------------
    def _generic(self, platform_cls) -> bool:
        """Whether the generic controller drives platforms of this class: programmable,
        and no plugin's controller drives it."""
        own = self._table("stx_controllers", "platform_name", "controller")
        return bool(getattr(platform_cls, "programmable", False)) and platform_cls.name not in own

    def drives(self, name: str) -> bool:
        """Whether a controller drives the platform called ``name`` (it runs programs):
        its own, or the generic one of a programmable chain platform."""
        if name in self._table("stx_controllers", "platform_name", "controller"):
            return True
        return self._generic(self.platform_info(name).cls)

    def program_formats(self, name: str) -> tuple:
        """The program suffixes of the controller that drives ``name`` (none: ())."""
        own = self._table("stx_controllers", "platform_name", "controller")
        if name in own:
            return tuple(own[name][0].formats)
        if self._generic(self.platform_info(name).cls):
            from stx.adapters.generic.controller import ChainController

            return ChainController.formats
        return ()

    def controller(self, platform):
        """The controller of ``platform`` (an instance, or a name for the default model):
        the one a plugin provides for it, else, for a programmable platform with a
        serial chain, the generic :class:`~stx.adapters.generic.controller.ChainController`."""
        if isinstance(platform, str):
            platform = self.platform(platform)
        table = self._table("stx_controllers", "platform_name", "controller")
        if platform.name in table:
            return table[platform.name][0](platform)
        if getattr(platform, "programmable", False) and hasattr(platform, "chain"):
            from stx.adapters.generic.controller import ChainController

            return ChainController(platform)
        raise InputError(f"no controller drives platform {platform.name!r} "
                         "(it has no program writer)")

    # -- registration pairs -------------------------------------------------
    def registration_pairs(self) -> list:
        """Declared registration pairs (:class:`stx.plugins.pairs.RegistrationPair`)."""
        if "stx_registration_pairs" not in self._cache:
            from .pairs import collect_pairs

            self._cache["stx_registration_pairs"] = collect_pairs(self)
        return list(self._cache["stx_registration_pairs"])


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
