"""Plugin discovery with real (temporary) distributions on sys.path, no mocks of pluggy."""

import importlib
import textwrap

import pytest

from stx.core import PluginError
from stx.plugins.registry import DISABLE_AUTOLOAD_ENV, PluginWarning, load_registry

PLATFORM_MODULE = """
import numpy as np
from stx.core import ChainPlatform, JointLimits, dh_chain
from stx.plugins import hookimpl

class Arm(ChainPlatform):
    name = {name!r}
    aliases = {aliases!r}
    joint_names = ("a", "b")
    description = "two-link test arm"

    def __init__(self, length=0.5):
        chain = dh_chain(self.joint_names, [(0, 0, length, 0), (0, 0, length, 0)])
        limits = JointLimits(self.joint_names, [-3, -3], [3, 3], [1, 1], [1, 1], [1, 1])
        super().__init__(chain, limits, {{"length": length}})

@hookimpl
def stx_platforms():
    return [Arm]
"""


def make_distribution(site, dist, module, source, entry_name=None):
    """A minimal installed distribution: a module and a dist-info with an stx entry point."""
    (site / f"{module}.py").write_text(source)
    info = site / f"{dist.replace('-', '_')}-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text(f"[stx]\n{entry_name or module} = {module}\n")


@pytest.fixture
def site(tmp_path, monkeypatch):
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delenv(DISABLE_AUTOLOAD_ENV, raising=False)
    yield tmp_path
    importlib.invalidate_caches()


def names(registry):
    return {i.name: i for i in registry.platforms()}


def test_builtins_are_plugins_of_the_stx_distribution():
    reg = load_registry(autoload=False)
    found = names(reg)
    assert {"motoman", "baxter"} <= set(found)
    assert found["motoman"].distribution == "stx"
    assert found["motoman"].plugin == "motoman"
    assert reg.platform_info("hp3jc").name == "motoman"
    assert reg.platform("HP3JC").name == "motoman"


def test_a_third_party_distribution_is_found(site):
    make_distribution(site, "stx-twolink", "stx_twolink_plugin",
                      PLATFORM_MODULE.format(name="twolink", aliases=("tl",)))
    importlib.invalidate_caches()
    reg = load_registry()
    info = reg.platform_info("tl")
    assert info.name == "twolink" and info.distribution == "stx-twolink"
    assert reg.platform("twolink", length=1.0).parameters == {"length": 1.0}
    assert "motoman" in names(reg)


def test_two_distributions_with_the_same_platform_name_are_an_error(site):
    make_distribution(site, "stx-arm-one", "stx_arm_one", PLATFORM_MODULE.format(name="arm", aliases=()))
    make_distribution(site, "stx-arm-two", "stx_arm_two", PLATFORM_MODULE.format(name="arm", aliases=()))
    importlib.invalidate_caches()
    with pytest.raises(PluginError) as err:
        load_registry().platforms()
    assert "stx-arm-one" in str(err.value) and "stx-arm-two" in str(err.value)
    assert "'arm'" in str(err.value)


def test_an_alias_that_shadows_a_builtin_is_an_error(site):
    make_distribution(site, "stx-fake-motoman", "stx_fake_motoman",
                      PLATFORM_MODULE.format(name="mymoto", aliases=("hp3jc",)))
    importlib.invalidate_caches()
    with pytest.raises(PluginError, match=r"'hp3jc' is registered twice: by stx .* and by stx-fake-motoman"):
        load_registry().platforms()


def test_a_plugin_that_fails_to_import_warns_and_the_rest_work(site):
    make_distribution(site, "stx-broken", "stx_broken_plugin", "import no_such_module_anywhere\n")
    make_distribution(site, "stx-good", "stx_good_plugin", PLATFORM_MODULE.format(name="good", aliases=()))
    importlib.invalidate_caches()
    with pytest.warns(PluginWarning, match=r"'stx_broken_plugin' from stx-broken failed to load"):
        reg = load_registry()
    assert {"motoman", "baxter", "good"} <= set(names(reg))


def test_autoload_can_be_disabled_by_environment(site, monkeypatch):
    make_distribution(site, "stx-hidden", "stx_hidden_plugin", PLATFORM_MODULE.format(name="hidden", aliases=()))
    importlib.invalidate_caches()
    assert "hidden" in names(load_registry())
    monkeypatch.setenv(DISABLE_AUTOLOAD_ENV, "1")
    found = names(load_registry())
    assert "hidden" not in found and "motoman" in found


def test_a_hook_returning_a_non_class_names_the_plugin(site):
    source = "from stx.plugins import hookimpl\n\n@hookimpl\ndef stx_platforms():\n    return ['nope']\n"
    make_distribution(site, "stx-wrong", "stx_wrong_plugin", source)
    importlib.invalidate_caches()
    with pytest.raises(PluginError, match=r"'stx_wrong_plugin' \(stx-wrong\) returned 'nope'"):
        load_registry().platforms()


def test_plugins_can_be_registered_from_a_script():
    namespace = {}
    exec(textwrap.dedent(PLATFORM_MODULE.format(name="scripted", aliases=())), namespace)

    class Plugin:
        stx_platforms = staticmethod(namespace["stx_platforms"])

    reg = load_registry(autoload=False, plugins=[("scripted", Plugin)])
    assert reg.platform("scripted").dof == 2
