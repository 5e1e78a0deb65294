"""core/plotting.py: the one place --plot figures are drawn and written."""

import pytest

from stx.core.errors import InputError


def test_a_figure_is_written_whole_or_not_at_all(tmp_path):
    from stx.core.plotting import pyplot, save_figure

    plt = pyplot()
    with pytest.raises(InputError, match="cannot draw this format"):
        save_figure(plt.figure(), tmp_path / "figure.nosuchformat")
    assert list(tmp_path.iterdir()) == []
    assert save_figure(plt.figure(), tmp_path / "f.png").read_bytes().startswith(b"\x89PNG")
