"""Transforms between any two platforms: registrations computed on first use,
cached, and composed along the best chain.

This is what the transfer pipeline calls::

    from stx.plugins.chains import transform_between

    human2motoman, report = transform_between(registry, "human", "motoman")
    points_in_motoman = human2motoman.apply(points_in_human)   # metres

The math is in :mod:`stx.core.registration`; this module only needs the
registry (which platforms exist, which pairs plugins declare).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

from stx.core.errors import InputError
from stx.core.hashing import content_hash
from stx.core.registration.graph import Chain, Edge, RegistrationGraph
from stx.core.registration.platforms import (SAMPLES, SEED, TRAJECTORIES, PairRegistration,
                                             pair_key, register_platforms, registration_settings)
from stx.core.registration.store import RegistrationStore
from stx.core.sim3 import Sim3

DEFAULT_SETTINGS = {"trajectories": TRAJECTORIES, "samples": SAMPLES, "seed": SEED}


@dataclass
class ChainReport:
    """How :func:`transform_between` got its transform.

    chain : Chain (path, composed transform, edges, accumulated residual).
    loops : list of {"loop", "before", "after"} inconsistencies (Sim(3)
        averaging ran when it is not empty).
    computed, cached : lists of "a->b" registrations computed now / read from the store.
    """

    chain: Chain
    loops: list = field(default_factory=list)
    computed: list = field(default_factory=list)
    cached: list = field(default_factory=list)

    @property
    def path(self) -> list:
        return list(self.chain.path)

    def to_dict(self) -> dict:
        out = self.chain.to_dict()
        out.update({"loops": self.loops, "computed": self.computed, "cached": self.cached})
        return out


def as_store(store) -> RegistrationStore:
    """A RegistrationStore from None (the default home), a path or a store."""
    if isinstance(store, RegistrationStore):
        return store
    return RegistrationStore(None if store is None else Path(store))


def register_pair(registry, source, target, motions: Sequence[str] | None = None, store=None,
                  settings: dict | None = None, progress=None, recompute: bool = False):
    """The registration ``source -> target``, from the store or computed (and stored).

    ``source``/``target``: platform names or instances. ``motions``: the
    standard motions to match (default: the declared pair's, else every
    motion both have). ``settings``: ``trajectories``, ``samples``, ``seed``.
    Returns (PairRegistration, "cached" or "computed").
    """
    src, dst = _instance(registry, source), _instance(registry, target)
    if motions is None:
        motions = declared_motions(registry, src.name, dst.name)
    settings = {**DEFAULT_SETTINGS, **(settings or {})}
    store = as_store(store)
    key = pair_key(src, dst, motions, registration_settings(**settings))
    if not recompute:
        cached = store.get(key)
        if cached is not None:
            return cached, "cached"
    registration = register_platforms(src, dst, motions, settings["trajectories"],
                                      settings["samples"], settings["seed"], progress=progress)
    store.put(registration, src.definition(), dst.definition())
    return registration, "computed"


def transform_between(registry, source, target, store=None, via: Sequence[str] | str = (),
                      progress=None, settings: dict | None = None, average: bool = True):
    """The similarity ``source2target`` (source base frame -> target base frame).

    Parameters
    ----------
    registry : stx.plugins.registry.Registry
    source, target : str or platform instance
        Names use the default models; instances are registered as they are
        (their ``definition()`` keys the cache).
    store : RegistrationStore, path or None
        Where registrations are cached (None: ``$STX_HOME``).
    via : platform name(s)
        Make the chain pass through these platforms, in order.
    progress : callable(done, total, label), optional
        Told about each step of each registration computed now.
    settings : dict, optional
        ``trajectories``, ``samples``, ``seed`` of the workspace clouds.
    average : bool
        Make loops consistent by Sim(3) averaging before choosing the chain.

    Returns
    -------
    (Sim3, ChainReport). Units: metres. Raises InputError when no chain of
    declared (or stored) registrations joins the platforms.
    """
    via = [via] if isinstance(via, str) else list(via)
    instances = {}
    for p in (source, target):
        inst = _instance(registry, p)
        instances.setdefault(inst.name, inst)
    src_name, dst_name = _instance_name(registry, source), _instance_name(registry, target)
    via = [registry.platform_info(v).name for v in via]
    for k, name in enumerate(via):
        if name in (src_name, dst_name):
            end = "source" if name == src_name else "target"
            raise InputError(f"--via {name}: it is the chain's {end}; --via names a platform "
                             "between them")
        if name in via[:k]:
            raise InputError(f"--via {name} is given twice: a chain passes a platform once")
    if src_name == dst_name and not via:
        return Sim3.identity(), ChainReport(RegistrationGraph().compose([src_name]))
    store = as_store(store)
    declared = registry.registration_pairs()
    links = [(p.source, p.target, p) for p in declared]
    links += _stored_links(registry, store, instances, {frozenset(l[:2]) for l in links})
    needed = _links_on_paths(links, [src_name, *via, dst_name])
    if not needed:
        raise InputError(f"no chain of registrations joins {src_name!r} to {dst_name!r}"
                         + (f" through {', '.join(via)}" if via else "")
                         + "; declare a pair (stx_registration_pairs) or run stx register")
    report = ChainReport(None)
    edges = []
    for a, b, how in needed:
        if isinstance(how, PairRegistration):
            registration, origin = how, "cached"
        else:
            registration, origin = register_pair(
                registry, instances.get(a) or _remember(instances, registry, a),
                instances.get(b) or _remember(instances, registry, b), how.motions, store,
                settings, _labelled(progress, f"{a}->{b}"))
        (report.computed if origin == "computed" else report.cached).append(f"{a}->{b}")
        edges.append(Edge(a, b, registration.transform, registration.rms,
                          registration.relative_rms, registration.inlier_fraction,
                          registration.iterations, origin, registration.target_inlier_fraction,
                          registration.tool_offset))
    graph = RegistrationGraph(edges)
    if average:
        graph, report.loops = graph.averaged()
    report.chain = graph.chain(src_name, dst_name, via)
    return report.chain.transform, report


# -- helpers -------------------------------------------------------------------
def _instance(registry, platform):
    return registry.platform(platform) if isinstance(platform, str) else platform


def _instance_name(registry, platform) -> str:
    return registry.platform_info(platform).name if isinstance(platform, str) else platform.name


def _remember(instances, registry, name):
    instances[name] = registry.platform(name)
    return instances[name]


def declared_motions(registry, a, b):
    """The motions a declared pair of platforms ``a`` and ``b`` matches (None: undeclared)."""
    for pair in registry.registration_pairs():
        if pair.platforms == frozenset((a, b)):
            return pair.motions
    return None


def _labelled(progress, label):
    if progress is None:
        return None
    return lambda done, total, what: progress(done, total, f"{label}: {what}")


def _stored_links(registry, store, instances, declared):
    """Stored registrations of undeclared pairs whose platforms' definitions
    match the models in use: (a, b, PairRegistration), best residual first."""
    known = {info.name for info in registry.platforms()}
    best = {}
    for registration, src_hash, dst_hash in store.entries():
        a, b = registration.source, registration.target
        if a not in known or b not in known or frozenset((a, b)) in declared:
            continue
        models = [instances.get(n) or registry.platform(n) for n in (a, b)]
        if (src_hash, dst_hash) != tuple(content_hash(m.definition()) for m in models):
            continue
        pair = frozenset((a, b))
        if pair not in best or registration.relative_rms < best[pair].relative_rms:
            best[pair] = registration
    return [(r.source, r.target, r) for r in best.values()]


def _links_on_paths(links, stops):
    """The links that lie on some simple path between consecutive ``stops``."""
    adjacency = {}
    for k, (a, b, _) in enumerate(links):
        adjacency.setdefault(a, []).append((b, k))
        adjacency.setdefault(b, []).append((a, k))
    used = set()
    for start, goal in zip(stops, stops[1:]):
        found = set()
        _walk(adjacency, start, goal, {start}, [], found)
        if not found:
            return []
        used |= found
    return [links[k] for k in sorted(used)]


def _walk(adjacency, node, goal, visited, trail, found):
    if node == goal:
        found.update(trail)
        return
    for other, k in adjacency.get(node, ()):
        if other not in visited:
            visited.add(other)
            trail.append(k)
            _walk(adjacency, other, goal, visited, trail, found)
            trail.pop()
            visited.remove(other)
