"""Figures of the stand (microscope_support.plotting and the chapter 2 figure functions):
drawn from the model's kinematics, readable at the size the book shows them (issue 10), and
drawn for what-if designs with overdamped modes (issue 13)."""

import re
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


def test_stand_geometry_is_the_models_kinematics():
    """The drawing's numbers come from the model: the joint positions, the world directions of
    the joint rotations (the spring axes) and the held force, computed apart from drawing."""
    from microscope_support.model.naming import COORDINATES

    result = evaluate(load_design(), 1)
    geometry = plotting.stand_geometry(result)
    positions = result.matrices.point_positions()
    assert np.allclose(geometry.chain, positions[[POINTS.index(p) for p in plotting.CHAIN]])
    axes = result.matrices.spring_axes()
    for joint in "OABC":
        for k, a in enumerate("xyz"):
            column = axes[:, COORDINATES.index(f"{joint}{a}")]
            assert np.allclose(geometry.spring_axes[joint][k], column / np.linalg.norm(column))
    assert np.allclose(geometry.force_n, [0.0, 0.0, -10.0])  # Table 2.2: Fz = -10 N, held
    assert np.allclose(geometry.force_point_m, positions[POINTS.index("Microscope")])
    # configuration 1: the Arm horizontal (B and C at one height, thesis section 2.1.2)
    assert geometry.points["B"][1] == pytest.approx(geometry.points["C"][1], abs=1e-9)


def test_stand_drawing_names_bodies_joints_springs_load_and_configurations():
    design = load_design()
    results = {c: evaluate(design, c) for c in range(1, 7)}
    fig = plotting.plot_stand_overview(results)
    assert len(fig.axes) == 1 + 6  # the annotated stand and the six configurations
    main = fig.axes[0]
    labels = {t.get_text() for t in main.texts}
    assert {"O", "A", "B", "C", "D", "Base", "Support", "Arm", "Yoke", "microscope"} <= labels
    assert any(t.startswith("load Fz = \N{MINUS SIGN}10 N") for t in labels), labels
    # three spring axes at each of the four joints and the load: 13 arrows
    assert len(main.collections) - 1 == 13  # (one more: the microscope's dot)
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert legend[:3] == [f"spring about {a}: TO{a}, TA{a}, TB{a}, TC{a}" for a in "xyz"]
    titles = [ax.get_title() for ax in fig.axes[1:]]
    assert titles[0] == "1: axes 1, 2 at 90°, axis 3 at 0°"
    assert titles[4] == "5: axes 1, 2 at 0°, axis 3 at +20°"
    # each small panel draws its configuration's chain from the model
    for ax, (c, result) in zip(fig.axes[1:], results.items()):
        x, z, y = ax.lines[0].get_data_3d()
        chain = result.matrices.point_positions()[[POINTS.index(p) for p in plotting.CHAIN]]
        assert np.allclose(np.column_stack([x, y, z]), chain), c
    assert fig.get_size_inches()[0] <= plotting.COLUMN_IN
    assert min(_tick_sizes(fig)) >= 9
    assert min(t.get_fontsize() for t in _texts(fig) if t.get_text()) >= 9
    with pytest.raises(ValueError, match="main configuration 7"):
        plotting.plot_stand_overview(results, main=7)


def test_stand_figure_of_the_chapter_is_the_drawing():
    fig = book.stand_figure(load_design())
    assert len(fig.axes) == 7
    assert fig.get_size_inches()[0] <= COLUMN_IN


def test_each_mode_is_described_in_words():
    result = evaluate(load_design(), 1)
    words = plotting.mode_description(result, 1)
    assert words.startswith("microscope along ")
    # the springs named hold the largest shares of the mode's strain energy
    _, _, shapes = result.mode_shapes
    energy = np.diag(result.matrices.stiffness) * np.abs(shapes[:, 0]) ** 2
    from microscope_support.model.naming import STIFFNESS_NAMES

    first = STIFFNESS_NAMES[int(np.argmax(energy))]
    assert f"springs {first} {100 * energy.max() / energy.sum():.0f} %" in words


def test_mode_shapes_of_all_twelve_modes_are_readable():
    result = evaluate(load_design(), 1)
    fig = book.modes_figure(result)
    assert len(fig.axes) == 12
    width, height = fig.get_size_inches()
    assert width <= COLUMN_IN and height > width  # a multi-row grid, not a thin strip
    assert min(_tick_sizes(fig)) >= 9
    titles = [ax.get_title() for ax in fig.axes]
    assert titles[0].startswith("Mode 1: 3.51 Hz")
    for k, ax in enumerate(fig.axes):
        assert {"O", "A", "B", "C", "D"} <= {t.get_text() for t in ax.texts}
        assert len(ax.lines) == 2  # undeformed and deformed
        # axes with units, and a line of words for each mode under its numbers
        assert (ax.get_xlabel(), ax.get_ylabel(), ax.get_zlabel()) == ("x [m]", "z [m]", "y [m]")
        assert plotting.mode_description(result, k + 1).split("; ")[0] in ax.get_title()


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
    assert re.search(r'<img alt="Animation of modes 1, 2 \(3 frames a period\): three-dimensional', html)


#: A unit in round brackets in an axis label ("time (s)"): the book writes "[s]" (issue 17).
ROUND_UNIT = re.compile(r"\((m|mm|s|Hz|kg|N|%|mm/N|rad|N m/rad)\)")


def _axis_labels(fig):
    labels = []
    for ax in fig.axes:
        labels += [ax.get_xlabel(), ax.get_ylabel()] + ([ax.get_zlabel()] if hasattr(ax, "get_zlabel") else [])
    return [label for label in labels if label]


def _data_points(fig, renderer):
    """Display coordinates of every plotted point of every 2-D axes."""
    points = []
    for ax in fig.axes:
        if hasattr(ax, "get_zlim"):
            continue
        for line in ax.lines:
            xy = np.column_stack(line.get_data()).astype(float)
            if len(xy):
                points.append(ax.transData.transform(xy))
    return np.vstack(points) if points else np.empty((0, 2))


def _study():
    from microscope_support.book.chapters import ch4_design_studies as page
    from microscope_support.studies import sweeps

    levels = {**page.levels_per_variable(5, 5)}
    return sweeps.one_at_a_time(levels=levels, configurations=(4,), design=load_design(), n_jobs=1)


@pytest.fixture(scope="module")
def chapter_figures():
    """Figures of chapters 2 and 4 that a test can make quickly, by name."""
    from microscope_support.book.chapters import ch4_design_studies as page
    from microscope_support.thesis import ch4 as thesis_ch4

    study = _study()
    s4 = thesis_ch4.thesis_scalars()["objective_s_config4_mm"]
    return {
        "release": lambda: book.release_figure(load_design(), [1, 4]),
        "stand": lambda: book.stand_figure(load_design()),
        "lengths": lambda: page.study_figure(study, page.LENGTH_PANELS, 4, thesis_s=s4),
        "stiffness": lambda: page.study_figure(study, page.joint_panels("T"), 4, thesis_s=s4),
        "damping": lambda: page.study_figure(study, page.joint_panels("z"), 4, thesis_s=s4),
        "inertia": lambda: page.study_figure(study, page.INERTIA_PANELS, 4, thesis_s=s4),
        "masses": lambda: page.study_figure(study, page.MASS_PANELS, 4, thesis_s=s4),
    }


@pytest.mark.parametrize("name", ["release", "stand", "lengths", "stiffness", "damping", "inertia", "masses"])
def test_figures_are_made_at_reading_size_with_one_unit_style(chapter_figures, name):
    """At most the column's width at 100 dpi (shown unscaled), every text at least 9 pt, units
    in square brackets."""
    fig = chapter_figures[name]()
    assert fig.get_size_inches()[0] <= COLUMN_IN and fig.dpi == 100
    assert min(_tick_sizes(fig)) >= 9
    texts = _texts(fig) + [t for legend in fig.legends for t in legend.get_texts()]
    texts += [t for ax in fig.axes if ax.get_legend() for t in ax.get_legend().get_texts()]
    assert min(t.get_fontsize() for t in texts if t.get_text()) >= 9
    bad = [label for label in _axis_labels(fig) if ROUND_UNIT.search(label)]
    assert not bad, bad


@pytest.mark.parametrize("name", ["lengths", "stiffness", "damping", "inertia", "masses"])
def test_no_legend_covers_data(chapter_figures, name):
    """Figures 13, 19, 22, 23 hid the 'thesis, initial' marker under a legend (issue 17):
    no legend box may contain a plotted point."""
    fig = chapter_figures[name]()
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    points = _data_points(fig, renderer)
    assert len(points)
    legends = list(fig.legends) + [ax.get_legend() for ax in fig.axes if ax.get_legend()]
    assert legends
    for legend in legends:
        box = legend.get_window_extent(renderer)
        inside = (points[:, 0] > box.x0) & (points[:, 0] < box.x1) & (points[:, 1] > box.y0) & (points[:, 1] < box.y1)
        assert not inside.any(), f"a legend covers {int(inside.sum())} data point(s)"


def _text_boxes(fig):
    """(text, window extent) of every visible text of the figure: titles, axis labels,
    annotations, tick labels."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    texts = []
    for ax in fig.axes:
        texts += [ax.title] + list(ax.texts)
        axes = (ax.xaxis, ax.yaxis) + ((ax.zaxis,) if hasattr(ax, "zaxis") else ())
        if getattr(ax, "_axis3don", ax.axison):  # a 3-D axes draws its own axes
            texts += [axis.label for axis in axes] + [t for axis in axes for t in axis.get_ticklabels()]
    return [(t.get_text(), t.get_window_extent(renderer)) for t in texts if t.get_text() and t.get_visible()]


@pytest.mark.parametrize("name", ["stand", "modes"])
def test_titles_do_not_run_into_axis_labels(name):
    """Figure 1's subplot titles ran into the axis labels of the panel above (issue 17): no
    panel title overlaps another panel's text."""
    fig = book.stand_figure(load_design()) if name == "stand" else book.modes_figure(evaluate(load_design(), 1))
    boxes = _text_boxes(fig)
    titles = [(ax.get_title(), ax.title.get_window_extent(fig.canvas.get_renderer())) for ax in fig.axes]
    for title, box in titles:
        if not title:
            continue
        for text, other in boxes:
            if text == title:
                continue
            assert not box.overlaps(other), f"title {title!r} runs into {text!r}"
