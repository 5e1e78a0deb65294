"""core/dictionary/plots.py: the learn / encode / decode figures, checked on the drawn figure
(axes, lines, labels, extents), not on pixels."""

import numpy as np
import pytest
from dictionary_helpers import reach_path, small_dictionary

from stx.core.path import CartesianPath

pytest.importorskip("matplotlib")

from stx.core.dictionary import plots  # noqa: E402  (after the skip: needs matplotlib)

HUMAN_LABELS = ["x (m, left)", "y (m, up)", "z (m, forward)"]
TOLERANCE = 0.001


def human(path):
    return CartesianPath(path.t, path.positions, frame="human")


def wobbled(path, mm=1.0):
    """``path`` with an error of up to ``mm`` along x (a stand-in for a reconstruction)."""
    positions = path.positions + np.outer(np.sin(7 * path.t), [mm / 1000, 0, 0])
    return CartesianPath(path.t, positions, frame=path.frame)


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plots.pyplot().close("all")


def drawn(fig):
    """``fig`` laid out and drawn; returns its renderer (for extents)."""
    fig.canvas.draw()
    return fig.canvas.get_renderer()


def panel_3d(fig):
    (ax,) = [ax for ax in fig.axes if ax.name == "3d"]
    return ax


def time_panels(fig, labels):
    """The 2-D axes whose y labels are ``labels``, in that order."""
    by_label = {ax.get_ylabel(): ax for ax in fig.axes if ax.name != "3d"}
    return [by_label[label] for label in labels]


def reconstruction(frame="human", starts=(0.0, 0.5, 1.0, 1.5), tolerance=TOLERANCE):
    original = reach_path()
    original = CartesianPath(original.t, original.positions, frame=frame)
    return original, plots.draw_reconstruction(
        original, wobbled(original), "13_17.amc on human", window_starts=np.array(starts),
        window_duration=0.5, tolerance_m=tolerance)


def goal_change(goal=(0.75, 0.2, 0.25), start=None):
    decoded = human(reach_path())
    moved = CartesianPath(decoded.t, decoded.positions + np.outer(
        np.linspace(0, 1, len(decoded)), np.subtract(goal, decoded.positions[-1])),
        frame="human")
    return decoded, moved, plots.draw_goal_change(decoded, moved, "demo.stx, goal", goal=goal,
                                                  start=start)


def dictionary_figure(errors=None):
    rng = np.random.default_rng(0)
    errors = rng.uniform(3e-4, 1e-3, 200) if errors is None else errors
    dictionary = small_dictionary(n_bases=7)     # 3 columns: the last row holds one basis
    return dictionary, plots.draw_dictionary(dictionary, errors, "200 held-out windows",
                                             tolerance_m=TOLERANCE)


# -- 3-D panels: the human frame stands upright ---------------------------------------------
@pytest.mark.parametrize("figure", ["reconstruction", "goal change"])
def test_a_human_path_is_drawn_with_y_vertical(figure):
    if figure == "reconstruction":
        path, fig = reconstruction()
    else:
        path, _, fig = goal_change()
    ax = panel_3d(fig)
    assert (ax.get_xlabel(), ax.get_ylabel(), ax.get_zlabel()) == \
        ("x (m, left)", "z (m, forward)", "y (m, up)")
    xs, ys, zs = ax.get_lines()[0].get_data_3d()
    np.testing.assert_allclose(zs, path.positions[:, 1])      # up is the path's y
    np.testing.assert_allclose(ys, path.positions[:, 2])
    np.testing.assert_allclose(xs, path.positions[:, 0])


def test_a_robot_path_keeps_z_vertical():
    path, fig = reconstruction(frame="motoman")
    ax = panel_3d(fig)
    assert ax.get_zlabel() == "z (m)"
    np.testing.assert_allclose(ax.get_lines()[0].get_data_3d()[2], path.positions[:, 2])


# -- encode: time panels, error against time, title ---------------------------------------
def test_reconstruction_draws_each_coordinate_on_its_own_shared_time_axis():
    path, fig = reconstruction()
    axes = time_panels(fig, HUMAN_LABELS + ["error (mm)"])
    for axis, ax in enumerate(axes[:3]):
        lines = {line.get_label(): line for line in ax.get_lines()}
        np.testing.assert_allclose(lines["original"].get_ydata(), path.positions[:, axis])
        np.testing.assert_allclose(lines["reconstruction"].get_xdata(), path.t)
        assert ax.get_shared_x_axes().joined(ax, axes[3])
    assert axes[3].get_xlabel() == "t (s)"
    assert not any(label.get_visible() and label.get_text()
                   for label in axes[0].get_xticklabels())      # time ticks: bottom only
    labels = [text.get_text() for text in axes[0].get_legend().get_texts()]
    assert labels == ["original", "reconstruction"]
    assert fig._suptitle.get_text() == "13_17.amc on human"


def test_reconstruction_error_panel_shows_mm_windows_and_tolerance():
    path, fig = reconstruction()
    (ax,) = time_panels(fig, ["error (mm)"])
    lines = {line.get_label(): line for line in ax.get_lines()}
    expected = np.abs(np.sin(7 * path.t))             # mm: a 1 mm wobble
    np.testing.assert_allclose(lines["error per sample"].get_ydata(), expected, atol=1e-9)
    np.testing.assert_allclose(lines["tolerance 1 mm"].get_ydata(), 1.0)
    collections = {c.get_label(): c for c in ax.collections}
    boundaries = collections["window boundaries"].get_segments()
    assert sorted(segment[0][0] for segment in boundaries) == [0.5, 1.0, 1.5]
    rms = collections["RMS per window"].get_segments()
    assert len(rms) == 4
    first = path.t <= 0.5
    assert rms[0][0][1] == pytest.approx(np.sqrt(np.mean(expected[first] ** 2)))
    assert {"error per sample", "RMS per window", "window boundaries"} <= \
        {text.get_text() for text in ax.get_legend().get_texts()}


def test_reconstruction_of_many_windows_leaves_out_their_boundaries():
    _, fig = reconstruction(starts=np.arange(0, 2.0, 0.02), tolerance=None)
    (ax,) = time_panels(fig, ["error (mm)"])
    labels = {c.get_label() for c in ax.collections}
    assert "RMS per window" in labels and "window boundaries" not in labels


def test_reconstruction_legend_and_time_panels_stay_off_the_3d_panel():
    _, fig = reconstruction()
    renderer = drawn(fig)
    cube = panel_3d(fig).get_tightbbox(renderer)
    for ax in time_panels(fig, HUMAN_LABELS + ["error (mm)"]):
        assert ax.get_tightbbox(renderer).x0 >= cube.x1          # y labels clear of the z ticks
    legend = time_panels(fig, HUMAN_LABELS[:1])[0].get_legend()
    assert not legend.get_window_extent(renderer).overlaps(cube)


# -- decode: legend, start and goal marked, spacing ---------------------------------------
def test_goal_change_marks_the_start_and_the_requested_goal():
    decoded, moved, fig = goal_change(start=(0.4, 0.0, 0.2))
    axes = time_panels(fig, HUMAN_LABELS)
    for axis, ax in enumerate(axes):
        lines = ax.get_lines()
        styles = {(line.get_label(), line.get_linestyle()) for line in lines}
        assert {("decoded", "-"), ("moved", "--")} <= styles
        stars = [line for line in lines if line.get_marker() == "*"]
        assert len(stars) == 1
        assert stars[0].get_xdata()[0] == moved.t[-1]
        assert stars[0].get_ydata()[0] == pytest.approx((0.75, 0.2, 0.25)[axis])
        starts = [line.get_ydata()[0] for line in lines
                  if line.get_marker() == "o" and len(line.get_xdata()) == 1]
        assert decoded.positions[0, axis] in starts and (0.4, 0.0, 0.2)[axis] in starts
    legend = [text.get_text() for text in axes[0].get_legend().get_texts()]
    assert legend == ["decoded", "moved", "start", "requested start", "requested goal"]
    star = [line for line in panel_3d(fig).get_lines() if line.get_marker() == "*"]
    np.testing.assert_allclose(np.ravel(star[0].get_data_3d()), [0.75, 0.25, 0.2])  # y up


def test_goal_change_time_labels_clear_the_3d_panel():
    _, _, fig = goal_change()
    renderer = drawn(fig)
    cube = panel_3d(fig).get_tightbbox(renderer)
    for ax in time_panels(fig, HUMAN_LABELS):
        assert ax.get_tightbbox(renderer).x0 >= cube.x1
        assert ax.yaxis.label.get_window_extent(renderer).x0 >= cube.x1


def test_goal_change_without_a_goal_draws_the_decoded_path_alone():
    decoded = human(reach_path())
    fig = plots.draw_goal_change(decoded, None, "demo.stx")
    legend = [text.get_text() for text in time_panels(fig, HUMAN_LABELS)[0]
              .get_legend().get_texts()]
    assert legend == ["decoded", "start"]


# -- learn: bases and histogram ------------------------------------------------------------
def test_dictionary_bases_are_unit_peak_shapes_with_a_colour_legend():
    dictionary, fig = dictionary_figure()
    bases = [ax for ax in fig.axes if ax.get_title().startswith("basis ")]
    assert len(bases) == dictionary.n_bases
    for ax in bases:
        peak = max(np.abs(line.get_ydata()).max() for line in ax.get_lines())
        assert peak == pytest.approx(1.0)
    assert "unit peak" in fig._suptitle.get_text()
    (legend,) = fig.legends
    assert [text.get_text() for text in legend.get_texts()] == ["x", "y", "z"]
    colours = {tuple(handle.get_color()) if not isinstance(handle.get_color(), str)
               else handle.get_color() for handle in legend.legend_handles}
    assert len(colours) == 3
    for k, ax in enumerate(bases):      # time shown under each column's lowest basis
        bottom = k >= 4
        assert ax.get_xlabel() == ("window time (0..1)" if bottom else "")
        assert ax.xaxis.get_tick_params()["labelbottom"] == bottom


def test_dictionary_histogram_says_what_it_counts_and_draws_the_tolerance():
    errors = np.r_[np.linspace(3e-4, 1e-3, 199), 6e-3]
    _, fig = dictionary_figure(errors)
    (hist,) = [ax for ax in fig.axes if ax.get_ylabel() == "windows"]
    assert hist.get_title().startswith("200 held-out windows")
    assert "1 of 200 above the tolerance" in hist.get_title()
    (line,) = hist.get_lines()
    np.testing.assert_allclose(line.get_xdata(), 1.0)               # mm
    assert "the last bin holds the 1 above" in hist.get_xlabel()   # outliers do not squeeze
    assert hist.get_xlim()[1] < 2.0


def test_dictionary_histogram_does_not_overlap_the_bases():
    _, fig = dictionary_figure()
    renderer = drawn(fig)
    (hist,) = [ax for ax in fig.axes if ax.get_ylabel() == "windows"]
    box = hist.get_tightbbox(renderer)
    for ax in fig.axes:
        if ax is not hist:
            assert not ax.get_tightbbox(renderer).overlaps(box), ax.get_title()
    # no empty band under the title: the top of the axes is within half an inch of it
    top = max(ax.get_tightbbox(renderer).y1 for ax in fig.axes)
    assert fig._suptitle.get_window_extent(renderer).y0 - top < 0.5 * fig.dpi


# -- text size, and the thin writers -------------------------------------------------------
@pytest.mark.parametrize("figure", ["dictionary", "reconstruction", "goal change"])
def test_every_text_is_at_least_8_points(figure):
    fig = {"dictionary": lambda: dictionary_figure()[1],
           "reconstruction": lambda: reconstruction()[1],
           "goal change": lambda: goal_change()[2]}[figure]()
    drawn(fig)
    texts = [fig._suptitle] + [t for legend in fig.legends for t in legend.get_texts()]
    for ax in fig.axes:
        axes = (ax.xaxis, ax.yaxis) + ((ax.zaxis,) if ax.name == "3d" else ())
        texts += [label for axis in axes for label in axis.get_ticklabels()]
        texts += [axis.label for axis in axes] + [ax.title]
        if ax.get_legend() is not None:
            texts += ax.get_legend().get_texts()
    sizes = [text.get_fontsize() for text in texts if text.get_visible() and text.get_text()]
    assert sizes and min(sizes) >= 8


def test_the_plot_functions_write_pngs(tmp_path):
    dictionary = small_dictionary(n_bases=7)
    path = human(reach_path())
    written = [plots.plot_dictionary(dictionary, np.full(10, 5e-4), tmp_path / "d.png"),
               plots.plot_reconstruction(path, wobbled(path), tmp_path / "r.png", title="r"),
               plots.plot_goal_change(path, None, tmp_path / "g.png", title="g")]
    for png in written:
        assert png.read_bytes()[:4] == b"\x89PNG"
