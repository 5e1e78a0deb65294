"""Registration pairs (the stx_registration_pairs hook), the cache, and transform_between."""

import json
import warnings

import numpy as np
import pytest

from stx.adapters.motoman import MotomanHP3JC
from stx.core import InputError, PluginError, Sim3
from stx.core.registration import RegistrationStore, default_home
from stx.core.registration.store import StoreWarning
from stx.plugins import hookimpl
from stx.plugins.chains import register_pair, transform_between
from stx.plugins.registry import load_registry

SMALL = {"trajectories": 150, "samples": 10, "seed": 0}  # 1,500 points per workspace


class HighBase(MotomanHP3JC):
    """A second HP3JC mounted 0.3 m higher, with wider limit margins (so that
    its workspace sample differs): a third platform to make a loop."""

    name = "hp3jc_high"
    aliases = ()

    def __init__(self, **kw):
        super().__init__(base_height=0.457, limit_margin_deg=10.0, **kw)


class LoopPlugin:
    @staticmethod
    @hookimpl
    def stx_platforms():
        return [HighBase]

    @staticmethod
    @hookimpl
    def stx_registration_pairs():
        return [("hp3jc_high", "baxter"), ("hp3jc_high", "motoman", ["sweep", "raise", "reach"])]


def plugin(pairs):
    class Declares:
        @staticmethod
        @hookimpl
        def stx_registration_pairs():
            return pairs
    return Declares


def test_the_builtin_plugins_declare_the_thesis_pairs():
    # through the stx_registration_pairs hook of the motoman and human plugins
    pairs = load_registry(autoload=False).registration_pairs()
    assert sorted((p.source, p.target, p.motions, p.distribution) for p in pairs) == [
        ("human", "baxter", ("sweep", "reach"), "stx"),
        ("motoman", "baxter", ("sweep", "reach", "raise"), "stx")]


@pytest.mark.parametrize("pairs, message", [
    ([("baxter", "motoman", ("sweep",))], "declared twice with different motions: by stx"),
    ([("motoman", "nosuch")], "unknown platform 'nosuch'"),
    ([("motoman",)], "expected \\(source, target\\)"),
    ([("baxter", "baxter")], "itself"),
    ([("motoman", "baxter", "sweep")], "sequence of names"),
])
def test_bad_declarations_name_the_plugin(pairs, message):
    reg = load_registry(autoload=False, plugins=[("declarer", plugin(pairs))])
    with pytest.raises(PluginError, match=message) as info:
        reg.registration_pairs()
    assert "declarer" in str(info.value)


def test_the_same_declaration_twice_is_harmless():
    reg = load_registry(autoload=False,
                        plugins=[("again", plugin([("baxter", "hp3jc", ["raise", "reach", "sweep"])]))])
    assert len(reg.registration_pairs()) == 2  # motoman-baxter and human-baxter


def test_stx_home_decides_the_default_store(monkeypatch, tmp_path):
    monkeypatch.setenv("STX_HOME", str(tmp_path / "home"))
    assert default_home() == tmp_path / "home"
    assert RegistrationStore().folder == tmp_path / "home" / "registrations"
    monkeypatch.delenv("STX_HOME")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    assert default_home() == tmp_path / "cache" / "stx"


def test_a_registration_is_cached_and_recomputed_when_a_definition_changes(tmp_path):
    reg = load_registry(autoload=False)
    store = RegistrationStore(tmp_path)
    first, origin = register_pair(reg, "motoman", "baxter", store=store, settings=SMALL)
    assert origin == "computed"
    files = list(store.folder.glob("*.json"))
    assert len(files) == 1 and files[0].name.startswith("motoman-baxter-")
    data = json.loads(files[0].read_text())
    assert {"scale", "rotation", "translation", "rms", "inlier_fraction", "iterations"} <= set(data)
    again, origin = register_pair(reg, "motoman", "baxter", store=store, settings=SMALL)
    assert origin == "cached" and again.transform.allclose(first.transform, atol=0)
    assert again.rms == first.rms and again.key == first.key
    # another tool is another definition: a miss, a new registration and a new file
    longer = MotomanHP3JC(tool_length=0.2)
    other, origin = register_pair(reg, longer, "baxter", store=store, settings=SMALL)
    assert origin == "computed" and other.key != first.key
    assert not other.transform.allclose(first.transform, atol=1e-3)
    assert len(list(store.folder.glob("*.json"))) == 2
    assert register_pair(reg, "motoman", "baxter", store=store, settings=SMALL)[1] == "cached"
    # other settings are another key too
    assert register_pair(reg, "motoman", "baxter", store=store,
                         settings={**SMALL, "seed": 1})[1] == "computed"


def test_an_unreadable_cache_file_is_ignored_and_replaced(tmp_path):
    reg = load_registry(autoload=False)
    store = RegistrationStore(tmp_path)
    first, _ = register_pair(reg, "motoman", "baxter", store=store, settings=SMALL)
    file = store.path(first.key, "motoman", "baxter")
    file.write_text('{"format": "stx-registration/1", "scale": ')
    with pytest.warns(StoreWarning, match="unreadable"):
        again, origin = register_pair(reg, "motoman", "baxter", store=store, settings=SMALL)
    assert origin == "computed" and again.transform.allclose(first.transform, atol=1e-12)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert register_pair(reg, "motoman", "baxter", store=store, settings=SMALL)[1] == "cached"


def test_transform_between_computes_on_first_use_and_inverts(tmp_path):
    reg = load_registry(autoload=False)
    calls = []
    m2b, report = transform_between(reg, "motoman", "baxter", store=tmp_path, settings=SMALL,
                                    progress=lambda done, total, what: calls.append((done, what)))
    assert report.path == ["motoman", "baxter"] and report.computed == ["motoman->baxter"]
    assert calls[0] == (0, "motoman->baxter: standard motions") and calls[-1][0] == 4
    b2m, report = transform_between(reg, "baxter", "motoman", store=tmp_path, settings=SMALL)
    assert report.cached == ["motoman->baxter"] and not report.computed
    assert b2m.allclose(m2b.inverse(), atol=1e-12)
    assert transform_between(reg, "hp3jc", "motoman", store=tmp_path)[0].allclose(Sim3.identity())
    lonely = load_registry(autoload=False, plugins=[("platform-only", _platform_only())])
    with pytest.raises(InputError, match="no chain"):
        transform_between(lonely, "motoman", "hp3jc_high", store=tmp_path, settings=SMALL)


def test_a_loop_of_pairs_is_averaged_and_chains_compose(tmp_path):
    reg = load_registry(autoload=False, plugins=[("loop", LoopPlugin)])
    h2m, report = transform_between(reg, "hp3jc_high", "motoman", store=tmp_path, settings=SMALL)
    assert sorted(report.computed) == ["hp3jc_high->baxter", "hp3jc_high->motoman",
                                       "motoman->baxter"]
    (loop,) = report.loops
    assert loop["before"]["rotation_deg"] + loop["before"]["translation"] > 1e-4
    assert loop["after"]["rotation_deg"] < 1e-5 and loop["after"]["translation"] < 1e-9
    # the two robots differ by the 0.3 m base height (and a little in reach)
    assert h2m.scale == pytest.approx(1.0, abs=0.05)
    np.testing.assert_allclose(h2m.translation, [0, 0, -0.3], atol=0.05)
    via, report_via = transform_between(reg, "hp3jc_high", "motoman", store=tmp_path,
                                        settings=SMALL, via="baxter")
    assert report_via.path == ["hp3jc_high", "baxter", "motoman"] and not report_via.computed
    e1, e2 = report_via.chain.edges
    assert via.allclose(e2.transform @ e1.transform, atol=1e-12)
    assert via.allclose(h2m, atol=1e-9)  # after averaging every chain agrees
    raw, raw_report = transform_between(reg, "hp3jc_high", "motoman", store=tmp_path,
                                        settings=SMALL, via="baxter", average=False)
    assert raw_report.loops == [] and not raw.allclose(via, atol=1e-6)


def test_a_stored_registration_of_an_undeclared_pair_joins_the_graph(tmp_path):
    reg = load_registry(autoload=False, plugins=[("platform-only", _platform_only())])
    # registered once by hand (as stx register --from hp3jc_high --to motoman does)
    register_pair(reg, "hp3jc_high", "motoman", store=tmp_path, settings=SMALL)
    _, report = transform_between(reg, "hp3jc_high", "baxter", store=tmp_path, settings=SMALL)
    assert report.path == ["hp3jc_high", "motoman", "baxter"]
    assert report.cached == ["hp3jc_high->motoman"]


def _platform_only():
    class Only:
        @staticmethod
        @hookimpl
        def stx_platforms():
            return [HighBase]
    return Only


def test_human_to_motoman_goes_through_baxter(tmp_path):
    reg = load_registry(autoload=False)
    h2m, report = transform_between(reg, "human", "motoman", store=tmp_path, settings=SMALL)
    assert report.path == ["human", "baxter", "motoman"]
    assert sorted(report.computed) == ["human->baxter", "motoman->baxter"]
    h2b, m2b = transform_between(reg, "human", "baxter", store=tmp_path, settings=SMALL)[0], \
        transform_between(reg, "motoman", "baxter", store=tmp_path, settings=SMALL)[0]
    assert h2m.allclose(m2b.inverse() @ h2b, atol=1e-12)
    # the human frame has y up and z ahead; Baxter's and the HP3JC's z up and x ahead
    up, ahead = h2m.rotation @ [0, 1, 0], h2m.rotation @ [0, 0, 1]
    assert up[2] > 0.95 and ahead[0] > 0.9
    # a human arm (0.65 m) is about the HP3JC's size
    assert 0.8 < h2m.scale < 1.3
