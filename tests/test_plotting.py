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


def test_equal_axes_draw_a_metre_as_long_on_every_axis():
    import numpy as np

    from stx.core.plotting import equal_axes, pyplot

    plt = pyplot()
    ax = plt.figure().add_subplot(projection="3d")
    # a flat path: 0.05 m in x, 0.25 m in y, 0.2 m in z (the demonstration on the HP3JC)
    points = np.array([[0.50, -0.25, 0.0], [0.55, 0.0, 0.2]])
    ax.plot(*points.T)
    equal_axes(ax, points)
    spans = [np.diff(get()) for get in (ax.get_xlim, ax.get_ylim, ax.get_zlim)]
    np.testing.assert_allclose(np.ravel(spans), 0.25)          # the widest span on each
    np.testing.assert_allclose([np.mean(get()) for get in (ax.get_xlim, ax.get_ylim,
                                                           ax.get_zlim)], [0.525, -0.125, 0.1])
    np.testing.assert_allclose(ax.get_box_aspect() / ax.get_box_aspect()[0], 1.0)
    assert (ax.get_xlabel(), ax.get_ylabel(), ax.get_zlabel()) == ("x (m)", "y (m)", "z (m)")
    plt.close("all")
