"""The repository's shape: import names, one-way dependencies, CI = README."""

import ast
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("name", ["core", "plugins", "adapters", "cli"])
def test_no_bare_top_level_packages_are_importable(name, tmp_path):
    code = f"import importlib.util, sys; sys.exit(importlib.util.find_spec({name!r}) is not None)"
    assert subprocess.run([sys.executable, "-c", code], cwd=tmp_path).returncode == 0


def test_stx_subpackages_import():
    import stx.adapters
    import stx.core
    import stx.plugins

    assert Path(stx.core.__file__).parent.name == "core"
    assert stx.plugins.hookimpl.project_name == "stx"


def imported_modules(path: Path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node.module


@pytest.mark.parametrize("path", sorted((REPO / "core").rglob("*.py")), ids=lambda p: p.name)
def test_core_imports_no_pluggy_click_or_adapters(path):
    for module in imported_modules(path):
        top = module.split(".")[0]
        assert top not in ("pluggy", "click"), f"{path.name} imports {module}"
        assert not module.startswith(("stx.adapters", "stx.plugins", "stx.cli")), \
            f"{path.name} imports {module}"


@pytest.mark.parametrize("path", sorted((REPO / "adapters").rglob("*.py")), ids=str)
def test_adapters_do_not_import_the_cli(path):
    for module in imported_modules(path):
        assert not module.startswith(("stx.cli", "click")), f"{path} imports {module}"


def test_every_package_folder_is_listed_in_pyproject():
    config = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]
    listed = set(config["packages"])
    dirs = {v: k for k, v in config["package-dir"].items()}
    for folder, package in dirs.items():
        for init in (REPO / folder).rglob("__init__.py"):
            rel = init.parent.relative_to(REPO / folder)
            name = ".".join((package,) + rel.parts)
            assert name in listed, f"{name} ({init.parent}) is missing from pyproject packages"


def readme_commands():
    text = (REPO / "README.md").read_text()
    return re.findall(r"^```(?:sh|bash)?\n(.*?)\n```", text, flags=re.M | re.S)


def test_ci_runs_the_readme_test_command():
    blocks = readme_commands()
    test_command = next(b for b in blocks if "pytest" in b)
    assert "\n" not in test_command.strip(), "the README test command must be one line"
    ci = (REPO / ".ci" / "run").read_text()
    assert test_command.strip() in ci


def test_no_shared_data_is_copied_into_the_repository():
    tracked = subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True).stdout
    copied = [f for f in tracked.split() if re.search(r"\.(amc|asf|urdf|xacro)$|msrc|skeleton3d", f, re.I)]
    assert not copied
