"""The registration graph: platforms are nodes, registrations are edges.

A transfer from A to C without a direct registration follows the path of
least accumulated residual. Edge weights are *relative* residuals (RMS
residual over the target workspace's RMS radius): a residual of ``e``
metres in B's frame becomes ``e * s_BC`` in C's, and ``s_BC`` is about
``size_C / size_B``, so relative residuals add up along a chain whatever the
platforms' sizes. Where the graph has loops, :meth:`RegistrationGraph.averaged`
makes the edges consistent by Sim(3) motion averaging.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass, field, replace
from typing import Sequence

import numpy as np

from ..errors import InputError
from ..sim3 import Sim3
from .averaging import average_sim3, averaged_edges, loop_inconsistency


@dataclass(frozen=True)
class Edge:
    """A registration ``source -> target``.

    transform : Sim3, source frame -> target frame.
    rms : float, metres in the target frame.
    relative_rms : float, ``rms`` over the target workspace's RMS radius (the weight).
    inlier_fraction, target_inlier_fraction : float, shares of the source
        and target points kept; iterations : int.
    origin : "computed", "cached", "averaged" or "" (who made it).
    tool_offset : ndarray (3, 3), the tool-frame offset (identity when unknown).
    """

    source: str
    target: str
    transform: Sim3
    rms: float
    relative_rms: float
    inlier_fraction: float = 1.0
    iterations: int = 0
    origin: str = ""
    target_inlier_fraction: float = 1.0
    tool_offset: np.ndarray = field(default_factory=lambda: np.eye(3), compare=False)

    def reversed(self) -> "Edge":
        return replace(self, source=self.target, target=self.source,
                       transform=self.transform.inverse(), rms=self.rms / self.transform.scale,
                       tool_offset=np.asarray(self.tool_offset).T,
                       inlier_fraction=self.target_inlier_fraction,
                       target_inlier_fraction=self.inlier_fraction)

    def to_dict(self) -> dict:
        out = {"source": self.source, "target": self.target}
        out.update(self.transform.to_dict())
        out.update({"rms": self.rms, "relative_rms": self.relative_rms,
                    "inlier_fraction": self.inlier_fraction,
                    "target_inlier_fraction": self.target_inlier_fraction,
                    "iterations": self.iterations, "origin": self.origin,
                    "tool_offset": np.asarray(self.tool_offset).tolist()})
        return out


@dataclass(frozen=True)
class Chain:
    """A composed registration along ``path``.

    transform : Sim3, path[0] frame -> path[-1] frame.
    edges : tuple of Edge, in order.
    rms : float, metres in the last frame: each edge's residual carried
        through the scales of the edges after it, summed (a bound on how far
        a point can be off, to first order).
    relative_rms : float, the sum of the edges' relative residuals.
    """

    path: tuple
    transform: Sim3
    edges: tuple
    rms: float
    relative_rms: float

    @property
    def inlier_fraction(self) -> float:
        """The weakest edge's inlier fraction (1 for a chain of no edges)."""
        return min((e.inlier_fraction for e in self.edges), default=1.0)

    @property
    def iterations(self) -> int:
        return sum(e.iterations for e in self.edges)

    @property
    def tool_offset(self) -> np.ndarray:
        """Tool-frame offset (3, 3) of the whole chain: the edges' offsets in order."""
        out = np.eye(3)
        for e in self.edges:
            out = out @ e.tool_offset
        return out

    def to_dict(self) -> dict:
        out = {"path": list(self.path)}
        out.update(self.transform.to_dict())
        out.update({"rms": self.rms, "relative_rms": self.relative_rms,
                    "inlier_fraction": self.inlier_fraction, "iterations": self.iterations,
                    "edges": [e.to_dict() for e in self.edges]})
        return out


class RegistrationGraph:
    """Registrations between platforms, usable in both directions."""

    def __init__(self, edges: Sequence[Edge] = ()):
        self._edges: dict[tuple, Edge] = {}
        for edge in edges:
            self.add(edge)

    def add(self, edge: Edge) -> None:
        """Add (or replace) the registration between ``edge.source`` and ``edge.target``."""
        if edge.source == edge.target:
            raise InputError(f"a registration of {edge.source!r} with itself is not an edge")
        if not (np.isfinite(edge.relative_rms) and edge.relative_rms >= 0):
            raise InputError(f"edge {edge.source!r} -> {edge.target!r} has no valid residual")
        self._edges.pop((edge.target, edge.source), None)
        self._edges[(edge.source, edge.target)] = edge

    @property
    def edges(self) -> list:
        return list(self._edges.values())

    def nodes(self) -> list:
        seen = []
        for a, b in self._edges:
            for n in (a, b):
                if n not in seen:
                    seen.append(n)
        return seen

    def edge(self, a: str, b: str) -> Edge:
        """The registration ``a -> b`` (a stored ``b -> a`` is inverted)."""
        if (a, b) in self._edges:
            return self._edges[(a, b)]
        if (b, a) in self._edges:
            return self._edges[(b, a)].reversed()
        raise InputError(f"no registration between {a!r} and {b!r}")

    def neighbours(self, node: str) -> list:
        return [b if a == node else a for a, b in self._edges if node in (a, b)]

    # -- paths ------------------------------------------------------------------
    def path(self, source: str, target: str, via: Sequence[str] = ()) -> list:
        """Nodes from ``source`` to ``target`` (through ``via`` in order) of least
        summed relative residual (Dijkstra)."""
        stops = [source, *via, target]
        for name in stops:
            if name not in self.nodes() and not (source == target and name == source):
                raise InputError(f"platform {name!r} has no registration; known: "
                                 f"{', '.join(sorted(self.nodes())) or 'none'}")
        path = [source]
        for a, b in zip(stops, stops[1:]):
            path += self._shortest(a, b)[1:]
        again = next((n for k, n in enumerate(path) if n in path[:k]), None)
        if again is not None and via:
            # each pass adds the registration's error again: a chain passes a platform once
            raise InputError(f"through {', '.join(via)} the chain would pass {again!r} twice "
                             f"({' -> '.join(path)}); a chain passes a platform once")
        return path

    def _shortest(self, source, target):
        best = {source: 0.0}
        previous = {}
        heap = [(0.0, source)]
        while heap:
            cost, node = heapq.heappop(heap)
            if node == target:
                break
            if cost > best.get(node, np.inf):
                continue
            for other in self.neighbours(node):
                new = cost + self.edge(node, other).relative_rms
                if new < best.get(other, np.inf):
                    best[other], previous[other] = new, node
                    heapq.heappush(heap, (new, other))
        if target not in best:
            raise InputError(f"no chain of registrations joins {source!r} to {target!r}")
        path = [target]
        while path[-1] != source:
            path.append(previous[path[-1]])
        return path[::-1]

    def chain(self, source: str, target: str, via: Sequence[str] = ()) -> Chain:
        """The composed registration along :meth:`path`."""
        return self.compose(self.path(source, target, via))

    def compose(self, path: Sequence[str]) -> Chain:
        """Compose the edges along ``path`` (a list of node names)."""
        edges = tuple(self.edge(a, b) for a, b in zip(path, path[1:]))
        transform = Sim3.identity()
        rms = 0.0
        for e in edges:
            transform = e.transform @ transform
            rms = rms * e.transform.scale + e.rms
        return Chain(tuple(path), transform, edges, rms, sum(e.relative_rms for e in edges))

    # -- loops ------------------------------------------------------------------
    def loops(self) -> list:
        """A basis of independent loops (node lists, first node repeated at the end)."""
        loops, parent = [], {}
        for root in self.nodes():
            if root in parent:
                continue
            parent[root] = None
            order = [root]
            tree = set()
            for node in order:
                for other in self.neighbours(node):
                    if other not in parent:
                        parent[other] = node
                        tree.add(frozenset((node, other)))
                        order.append(other)
            for a, b in self._edges:
                if a in order and frozenset((a, b)) not in tree:
                    loops.append(_tree_loop(parent, a, b))
        return loops

    def inconsistency(self, loop: Sequence[str]) -> dict:
        """:func:`loop_inconsistency` of the edges around ``loop``."""
        return loop_inconsistency([self.edge(a, b).transform for a, b in zip(loop, loop[1:])])

    def averaged(self) -> tuple["RegistrationGraph", list]:
        """A consistent copy of the graph, and a report per loop.

        Each connected part with loops is averaged (edge weights
        ``1 / relative_rms**2``); the report lists each loop with its
        inconsistency ``before`` and ``after``. A graph without loops is
        returned unchanged with an empty report.
        """
        loops = self.loops()
        if not loops:
            return self, []
        floor = 1e-9
        averaged = RegistrationGraph()
        for part in self._components():
            edges = [e for e in self.edges if e.source in part]
            if len(edges) < len(part):  # a tree: nothing to average
                for e in edges:
                    averaged.add(e)
                continue
            poses = average_sim3(part, [(e.source, e.target, e.transform,
                                         1.0 / max(e.relative_rms, floor) ** 2) for e in edges])
            for e, t in zip(edges, averaged_edges(poses, [(e.source, e.target) for e in edges])):
                averaged.add(replace(e, transform=t, origin="averaged"))
        report = [{"loop": list(loop), "before": self.inconsistency(loop),
                   "after": averaged.inconsistency(loop)} for loop in loops]
        return averaged, report

    def _components(self) -> list:
        parts, seen = [], set()
        for node in self.nodes():
            if node in seen:
                continue
            part, frontier = [node], [node]
            seen.add(node)
            while frontier:
                for other in self.neighbours(frontier.pop()):
                    if other not in seen:
                        seen.add(other)
                        part.append(other)
                        frontier.append(other)
            parts.append(part)
        return parts


def _tree_loop(parent, a, b):
    """The loop closed by the non-tree edge a-b: a .. common ancestor .. b, a."""
    up_a = [a]
    while parent[up_a[-1]] is not None:
        up_a.append(parent[up_a[-1]])
    up_b = [b]
    while up_b[-1] not in up_a:
        up_b.append(parent[up_b[-1]])
    meet = up_b[-1]
    down = up_a[:up_a.index(meet) + 1]  # a .. meet
    return down + up_b[-2::-1] + [a]    # a .. meet .. b, a
