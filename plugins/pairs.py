"""Registration pairs declared through the ``stx_registration_pairs`` hook."""

from __future__ import annotations

from dataclasses import dataclass

from stx.core.errors import PluginError


@dataclass(frozen=True)
class RegistrationPair:
    """A declared registration: ``source`` onto ``target`` (platform names) by
    matching the standard ``motions`` (None: every motion both have)."""

    source: str
    target: str
    motions: tuple | None
    distribution: str
    plugin: str

    @property
    def platforms(self) -> frozenset:
        return frozenset((self.source, self.target))


def collect_pairs(registry) -> list:
    """Every declared pair once, in registration order; conflicting ones are errors."""
    pairs: dict[frozenset, RegistrationPair] = {}
    for plugin, items in registry._results("stx_registration_pairs"):
        dist = registry.distributions.get(plugin, plugin)
        for item in items:
            pair = _parse(registry, item, plugin, dist)
            other = pairs.get(pair.platforms)
            if other is None:
                pairs[pair.platforms] = pair
            elif (set(other.motions or ()) != set(pair.motions or ())
                  or (other.motions is None) != (pair.motions is None)):
                raise PluginError(
                    f"registration pair {pair.source!r}-{pair.target!r} is declared twice with "
                    f"different motions: by {other.distribution} (plugin {other.plugin!r}) and "
                    f"by {dist} (plugin {plugin!r})")
    return list(pairs.values())


def _parse(registry, item, plugin, dist) -> RegistrationPair:
    where = f"plugin {plugin!r} ({dist}) returned {item!r} from stx_registration_pairs"
    if not isinstance(item, (tuple, list)) or len(item) not in (2, 3):
        raise PluginError(f"{where}: expected (source, target) or (source, target, motions)")
    source, target = item[0], item[1]
    motions = item[2] if len(item) == 3 else None
    if not (isinstance(source, str) and isinstance(target, str)):
        raise PluginError(f"{where}: platform names must be strings")
    try:
        source = registry.platform_info(source).name
        target = registry.platform_info(target).name
    except Exception as exc:  # an unknown platform: the plugin's fault
        raise PluginError(f"{where}: {exc}") from None
    if source == target:
        raise PluginError(f"{where}: a platform cannot be registered with itself")
    if motions is not None:
        if isinstance(motions, str) or not all(isinstance(m, str) for m in motions) or not motions:
            raise PluginError(f"{where}: motions must be a non-empty sequence of names")
        motions = tuple(motions)
    return RegistrationPair(source, target, motions, dist, plugin)
