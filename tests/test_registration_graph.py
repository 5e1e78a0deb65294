"""Registration graph: chains compose like direct composition; Sim(3) averaging closes loops."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from stx.core import InputError, Sim3
from stx.core.registration import Edge, RegistrationGraph, average_sim3, loop_inconsistency
from stx.core.sim3 import rotation_about


def random_sim3(rng):
    return Sim3(rng.uniform(0.3, 3.0), Rotation.random(random_state=rng).as_matrix(),
                rng.uniform(-1, 1, 3))


def noisy(transform, rng, degrees=1.0, scale=0.01, shift=0.01):
    r = rotation_about(rng.normal(size=3), np.radians(degrees) * rng.uniform(0.5, 1))
    return Sim3(transform.scale * np.exp(rng.normal(scale=scale)), r @ transform.rotation,
                transform.translation + rng.normal(scale=shift, size=3))


def test_a_chain_composes_exactly_like_direct_composition():
    rng = np.random.default_rng(0)
    a2b, b2c, c2d = (random_sim3(rng) for _ in range(3))
    graph = RegistrationGraph([Edge("a", "b", a2b, 0.01, 0.02), Edge("c", "b", b2c.inverse(), 0.03, 0.01),
                               Edge("c", "d", c2d, 0.005, 0.03)])
    chain = graph.chain("a", "d")
    assert chain.path == ("a", "b", "c", "d")
    assert chain.transform.allclose(c2d @ b2c @ a2b, atol=1e-12)
    p = rng.normal(size=(10, 3))
    np.testing.assert_allclose(chain.transform.apply(p), c2d.apply(b2c.apply(a2b.apply(p))), atol=1e-12)
    assert graph.chain("d", "a").transform.allclose(chain.transform.inverse(), atol=1e-12)
    # residuals carried through the later scales: e_ab s_bc s_cd + e_bc s_cd + e_cd
    b2c_rms = 0.03 / b2c.inverse().scale  # the stored c->b residual read in c's frame
    expected = (0.01 * b2c.scale + b2c_rms) * c2d.scale + 0.005
    assert chain.rms == pytest.approx(expected)
    assert chain.relative_rms == pytest.approx(0.06)


def test_the_chain_follows_the_least_accumulated_relative_residual():
    t = Sim3.identity()
    graph = RegistrationGraph([Edge("human", "baxter", t, 0.02, 0.02), Edge("motoman", "baxter", t, 0.02, 0.03),
                               Edge("human", "motoman", t, 0.09, 0.09)])
    assert graph.path("human", "motoman") == ["human", "baxter", "motoman"]
    graph.add(Edge("human", "motoman", t, 0.01, 0.04))
    assert graph.path("human", "motoman") == ["human", "motoman"]
    assert graph.path("human", "motoman", via=["baxter"]) == ["human", "baxter", "motoman"]


def test_a_via_that_only_a_detour_reaches_is_refused_naming_the_platform_passed_twice():
    """human - baxter - motoman, with ur5 hanging off baxter: through ur5 the chain would
    pass baxter twice (adding its registration's error again)."""
    t = Sim3.identity()
    graph = RegistrationGraph([Edge("human", "baxter", t, 0.02, 0.02),
                               Edge("motoman", "baxter", t, 0.02, 0.03),
                               Edge("ur5", "baxter", t, 0.02, 0.03)])
    with pytest.raises(InputError, match=r"through ur5 the chain would pass 'baxter' twice "
                                         r"\(human -> baxter -> ur5 -> baxter -> motoman\)"):
        graph.path("human", "motoman", via=["ur5"])
    assert graph.path("human", "ur5") == ["human", "baxter", "ur5"]
    graph.add(Edge("ur5", "motoman", t, 0.02, 0.03))
    assert graph.path("human", "motoman", via=["ur5"]) == ["human", "baxter", "ur5", "motoman"]


def test_unconnected_platforms_are_an_error():
    graph = RegistrationGraph([Edge("a", "b", Sim3.identity(), 0.1, 0.1),
                               Edge("c", "d", Sim3.identity(), 0.1, 0.1)])
    with pytest.raises(InputError, match="no chain"):
        graph.chain("a", "d")
    with pytest.raises(InputError, match="no registration"):
        graph.chain("a", "zzz")


def test_loops_form_a_cycle_basis():
    t = Sim3.identity()
    edges = [("a", "b"), ("b", "c"), ("c", "a"), ("c", "d"), ("d", "b"), ("e", "f")]
    graph = RegistrationGraph([Edge(x, y, t, 0.1, 0.1) for x, y in edges])
    loops = graph.loops()
    assert len(loops) == len(edges) - 6 + 2  # E - V + components
    for loop in loops:
        assert loop[0] == loop[-1] and len(set(loop[:-1])) == len(loop) - 1
        for x, y in zip(loop, loop[1:]):
            graph.edge(x, y)  # every step is an edge


def test_an_exact_loop_is_consistent_and_averaging_leaves_it_alone():
    rng = np.random.default_rng(1)
    poses = {n: random_sim3(rng) for n in "abc"}  # node -> world
    edge = {(i, j): poses[j].inverse() @ poses[i] for i, j in [("a", "b"), ("b", "c"), ("c", "a")]}
    graph = RegistrationGraph([Edge(i, j, t, 0.01, 0.01) for (i, j), t in edge.items()])
    loop = graph.loops()[0]
    assert max(graph.inconsistency(loop).values()) < 1e-9
    averaged, report = graph.averaged()
    for (i, j), t in edge.items():
        assert averaged.edge(i, j).transform.allclose(t, atol=1e-9)
    assert report[0]["before"]["rotation_deg"] < 1e-5


def test_loop_inconsistency_measures_the_composition_around_the_loop():
    r = rotation_about([0, 0, 1], np.radians(3.0))
    steps = [Sim3(1.1, r, [0.1, 0, 0]), Sim3(1 / 1.1, np.eye(3), [0, 0, 0])]
    out = loop_inconsistency(steps)
    assert out["rotation_deg"] == pytest.approx(3.0)
    assert out["scale"] == pytest.approx(0.0, abs=1e-12)
    assert out["translation"] == pytest.approx(0.1 / 1.1)


@pytest.mark.parametrize("seed", range(4))
def test_averaging_closes_loops_and_brings_edges_closer_to_the_truth(seed):
    rng = np.random.default_rng(seed)
    names = ["human", "baxter", "motoman", "ur5"]
    truth = {n: random_sim3(rng) for n in names}
    pairs = [("human", "baxter"), ("motoman", "baxter"), ("human", "motoman"),
             ("ur5", "baxter"), ("ur5", "motoman")]
    exact = {p: truth[p[1]].inverse() @ truth[p[0]] for p in pairs}
    graph = RegistrationGraph([Edge(i, j, noisy(exact[(i, j)], rng), 0.01, 0.01) for i, j in pairs])
    averaged, report = graph.averaged()
    assert len(report) == 2
    for entry in report:
        before, after = entry["before"], entry["after"]
        assert before["rotation_deg"] > 0.1
        # (arccos of the trace resolves angles to about 1e-6 degrees)
        assert after["rotation_deg"] < 1e-5 and after["scale"] < 1e-9 and after["translation"] < 1e-9

    def error(t, true):
        angle = Sim3(1, t.rotation @ true.rotation.T, np.zeros(3)).rotation_angle()
        return angle + abs(np.log(t.scale / true.scale))

    measured = np.mean([error(graph.edge(*p).transform, exact[p]) for p in pairs])
    consistent = np.mean([error(averaged.edge(*p).transform, exact[p]) for p in pairs])
    assert consistent < measured
    # every chain between two platforms now gives the same transform
    direct = averaged.compose(["human", "motoman"]).transform
    assert averaged.compose(["human", "baxter", "motoman"]).transform.allclose(direct, atol=1e-9)
    assert averaged.compose(["human", "baxter", "ur5", "motoman"]).transform.allclose(direct, atol=1e-9)


def test_average_sim3_needs_a_connected_graph():
    t = Sim3.identity()
    with pytest.raises(InputError, match="connect"):
        average_sim3(["a", "b", "c"], [("a", "b", t, 1.0)])
