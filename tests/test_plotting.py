"""Figures of the stand (microscope_support.plotting and the chapter 2 figure functions):
drawn from the model's kinematics, readable at the size the book shows them (issue 10), and
drawn for what-if designs with overdamped modes (issue 13)."""

import warnings

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from microscope_support import evaluate, load_design, plotting  # noqa: E402
from microscope_support.book.chapters import ch2_model as book  # noqa: E402
from microscope_support.design import DesignError, PracticalRangeWarning  # noqa: E402
from microscope_support.model.matrices import POINTS  # noqa: E402

#: The book's text column is about 7.7 in at 100 dpi: figures no wider are shown unscaled.
COLUMN_IN = 7.7


def _texts(fig):
    return [t for ax in fig.axes for t in ax.texts + [ax.title]] + list(fig.texts)


def _tick_sizes(fig):
    sizes = []
    for ax in fig.axes:
        axes = (ax.xaxis, ax.yaxis) + ((ax.zaxis,) if hasattr(ax, "zaxis") else ())
        for axis in axes:
            sizes += [label.get_fontsize() for label in axis.get_ticklabels() if label.get_text()]
    return sizes


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def test_stand_drawing_labels_the_joints_and_links_at_the_models_positions():
    result = evaluate(load_design(), 4)
    fig = plt.figure(figsize=(4, 4))
    ax = fig.add_subplot(projection="3d")
    plotting.plot_stand(ax, result)
    labels = {t.get_text() for t in ax.texts}
    assert {"O", "A", "B", "C", "D", "Base", "Support", "Arm", "Yoke"} <= labels
    x, z, y = ax.lines[0].get_data_3d()  # plot axes (x, z, y): y up
    positions = result.matrices.point_positions()
    chain = positions[[POINTS.index(p) for p in plotting.CHAIN]]
    assert np.allclose(np.column_stack([x, y, z]), chain)


def test_stand_figure_of_the_six_configurations_fits_the_column():
    fig = book.stand_figure(load_design())
    assert len(fig.axes) == 6
    assert fig.get_size_inches()[0] <= COLUMN_IN
    assert min(_tick_sizes(fig)) >= 9
    assert min(t.get_fontsize() for t in _texts(fig) if t.get_text()) >= 9


def test_mode_shapes_of_all_twelve_modes_are_readable():
    result = evaluate(load_design(), 1)
    fig = book.modes_figure(result)
    assert len(fig.axes) == 12
    width, height = fig.get_size_inches()
    assert width <= COLUMN_IN and height > width  # a multi-row grid, not a thin strip
    assert min(_tick_sizes(fig)) >= 9
    titles = [ax.get_title() for ax in fig.axes]
    assert titles[0].startswith("Mode 1: 3.51 Hz")
    for ax in fig.axes:
        assert {"O", "A", "B", "C", "D"} <= {t.get_text() for t in ax.texts}
        assert len(ax.lines) == 2  # undeformed and deformed


def test_an_overdamped_mode_is_drawn_as_such():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PracticalRangeWarning)
        result = evaluate(load_design().with_values(TBx=2.0e3), 1)
    modes = result.modes
    overdamped = int(np.flatnonzero(modes["damping_ratio"].to_numpy() >= 1)[0]) + 1
    fig = book.modes_figure(result)
    assert len(fig.axes) == len(modes) == 12
    ax = fig.axes[overdamped - 1]
    assert "overdamped" in ax.get_title()
    assert len(ax.lines) == 1 and any("no oscillation" in t.get_text() for t in ax.texts)
    # the modes after it keep their own shapes (the one numbering: Result.modes, Adams's order)
    after = fig.axes[overdamped]
    f_after = modes["undamped_natural_frequency_hz"].iloc[overdamped]
    assert after.get_title().startswith(f"Mode {overdamped + 1}: {f_after:#.3g}".rstrip("."))
    with pytest.raises(DesignError, match="1..12"):
        plotting.plot_mode_shape(fig.axes[0], result, 13)


def test_release_figure_panels_do_not_clip_each_others_labels():
    fig = book.release_figure(load_design(), [1, 4])
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    boxes = [ax.yaxis.label.get_window_extent(renderer) for ax in fig.axes]
    axes_boxes = [ax.get_window_extent(renderer) for ax in fig.axes]
    assert not boxes[0].overlaps(boxes[1])
    for k, label in enumerate(boxes):
        other = axes_boxes[1 - k]
        assert not label.overlaps(other), "a y-label runs into the other panel"
        assert fig.bbox.contains(label.x0, label.y0) and fig.bbox.contains(label.x1, label.y1)
    assert fig.get_size_inches()[0] <= COLUMN_IN
    assert min(_tick_sizes(fig)) >= 9
    legends = [t.get_text() for ax in fig.axes for t in ax.get_legend().get_texts()]
    assert "thesis: static 1.02 mm" in legends and "thesis: static 1.22 mm" in legends


def test_animation_plays_offline_and_has_a_still():
    output = plotting.animate_modes(evaluate(load_design(), 4), (1, 2), frames=3, dpi=40)
    bundle = output._repr_mimebundle_()
    assert set(bundle) == {"text/html", "image/png", "text/plain"}
    html = bundle["text/html"]
    assert "<script" in html and "data:image/png;base64" in html
    assert "http://" not in html and "https://" not in html  # nothing to fetch: plays offline
    assert ".fa-play::before" in html  # the player's icons without Font Awesome
    assert bundle["text/plain"].startswith("Animation of modes 1, 2")
