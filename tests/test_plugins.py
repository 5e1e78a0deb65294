"""Plugin discovery with real (temporary) distributions on sys.path, no mocks of pluggy."""

import importlib
import textwrap

import numpy as np
import pytest

from stx.core import InputError
from stx.plugins import hookimpl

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


def twolink_registry(*extra):
    from twolink import Plugin

    return load_registry(autoload=False, plugins=[("twolink", Plugin), *extra])


def test_readers_claim_files_by_content(tmp_path):
    """stx_readers: the reader is chosen by what the file holds, not its name."""
    reg = twolink_registry()
    data = tmp_path / "motion.txt"  # wrong suffix, right content
    data.write_text("t,a,b\n0,0,0\n1,0.5,0.5\n")
    reader = reg.reader_for(data)
    assert reader.name == "twolink-csv"
    rec = reader.read(data)
    assert rec.platform == "twolink" and len(rec.path) == 2
    np.testing.assert_allclose(rec.path.positions[0], [1.0, 0, 0])
    other = tmp_path / "other.csv"
    other.write_text("x,y\n1,2\n")
    with pytest.raises(InputError, match="no reader recognizes"):
        reg.reader_for(other)
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    with pytest.raises(InputError, match="empty.csv: the file is empty"):
        reg.reader_for(empty)


def test_two_readers_claiming_a_file_tie_break_on_the_suffix(tmp_path):
    from twolink import JointCsvReader

    class TextReader(JointCsvReader):
        name = "twolink-txt"
        extensions = (".txt",)

    class SecondPlugin:
        @staticmethod
        @hookimpl
        def stx_readers():
            return [TextReader]

    reg = twolink_registry(("second", SecondPlugin))
    for suffix, want in ((".txt", "twolink-txt"), (".csv", "twolink-csv")):
        f = tmp_path / f"m{suffix}"
        f.write_text("t,a,b\n0,0,0\n")
        assert reg.reader_for(f).name == want
    f = tmp_path / "m.dat"
    f.write_text("t,a,b\n0,0,0\n")
    with pytest.raises(PluginError, match="'twolink-csv' and 'twolink-txt' both claim"):
        reg.reader_for(f)
    assert reg.reader_for(f, format="twolink-txt").name == "twolink-txt"


def test_controllers_are_found_per_platform():
    """stx_controllers: one controller per platform, built with the platform instance."""
    reg = twolink_registry()
    ctrl = reg.controller("twolink")
    assert ctrl.platform.name == "twolink"

    class Duplicate:
        @staticmethod
        @hookimpl
        def stx_controllers():
            from twolink import TwoLinkController
            return [TwoLinkController]

    with pytest.raises(PluginError, match="controller name 'twolink' is registered twice"):
        twolink_registry(("dup", Duplicate)).controller("twolink")
