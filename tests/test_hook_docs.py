"""Every hook has a docstring, an entry in docs/plugins.md and a test that uses it."""

import inspect
from pathlib import Path

import pytest

from stx.plugins import hookspecs

REPO = Path(__file__).resolve().parents[1]
HOOKS = [name for name, fn in inspect.getmembers(hookspecs, inspect.isfunction)
         if name.startswith("stx_")]


def test_there_are_hooks():
    assert "stx_platforms" in HOOKS


@pytest.mark.parametrize("hook", HOOKS)
def test_hook_has_a_docstring(hook):
    doc = inspect.getdoc(getattr(hookspecs, hook))
    assert doc and len(doc) > 40, f"hook {hook} lacks a docstring"


@pytest.mark.parametrize("hook", HOOKS)
def test_hook_is_documented_in_docs(hook):
    text = (REPO / "docs" / "plugins.md").read_text()
    assert f"### `{hook}`" in text, f"docs/plugins.md has no section '### `{hook}`'"


@pytest.mark.parametrize("hook", HOOKS)
def test_hook_is_exercised_by_a_test(hook):
    this = Path(__file__).name
    users = [p.name for p in (REPO / "tests").glob("test_*.py")
             if p.name != this and hook in p.read_text()]
    assert users, f"no test under tests/ mentions {hook}"
