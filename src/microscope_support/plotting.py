"""Figures of the stand (matplotlib): the stand drawn from the model's own kinematics, its mode
shapes, an animation of its modes and the release response.

Library code: it draws any :class:`~microscope_support.dynamics.evaluation.Result` and knows
nothing of the thesis. Sizes are chosen for the book's text column (about 7.7 in at 100 dpi,
so the figures are shown at their own size and a 9 pt label stays 9 pt).

Axes are the model's (Adams's): x and z horizontal, y vertical (up). The drawings put y up.
"""

from __future__ import annotations

import base64
import io
import re
from dataclasses import dataclass

import numpy as np

from microscope_support.model.matrices import POINTS
from microscope_support.model.naming import BODIES

__all__ = [
    "CHAIN",
    "LINKS",
    "mode_number_text",
    "mode_description",
    "StandGeometry",
    "stand_geometry",
    "configuration_title",
    "draw_stand",
    "plot_stand",
    "plot_stand_overview",
    "plot_mode_shape",
    "mode_shape_grid",
    "animate_modes",
    "AnimationOutput",
    "plot_release_response",
    "COLUMN_IN",
    "READING_RC",
    "reading_size",
]

#: The chain drawn as the stand: O - A - B - C - D, the microscope's centre of mass last.
CHAIN = ("O", "A", "B", "C", "D", "Microscope")
_CHAIN_INDEX = [POINTS.index(p) for p in CHAIN]
#: The links between the joints (thesis section 2.1.1, Figure 2.1): name, from, to.
LINKS = tuple((BODIES[i], CHAIN[i], CHAIN[i + 1]) for i in range(4))
#: The joints labelled in the drawings.
JOINT_LABELS = ("O", "A", "B", "C", "D")

#: Font sizes [pt] at the figure's own size (the book shows the figures unscaled).
TICK_PT, LABEL_PT, TITLE_PT = 9, 9, 10
#: Width of the book's text column [inch] at 100 dpi: a figure this wide is shown unscaled,
#: so that its 9 pt labels read as 9 pt (issue 17: no figure shrunk to 70 %).
COLUMN_IN = 7.6
#: matplotlib settings of a figure at reading size: 100 dpi (the PNG's pixels are the
#: page's), every text at least 9 pt.
READING_RC = {
    "figure.dpi": 100,
    "savefig.dpi": 100,
    "font.size": 9,
    "axes.labelsize": 9,
    "axes.titlesize": 10,
    "xtick.labelsize": 9,
    "ytick.labelsize": 9,
    "legend.fontsize": 9,
    "legend.title_fontsize": 9,
    "figure.titlesize": 10,
}


def reading_size(extra_rc: dict | None = None):
    """Set :data:`READING_RC` and ``extra_rc`` (call before making a figure for the book);
    returns :mod:`matplotlib.pyplot`.

    Parameters
    ----------
    extra_rc : dict, optional
        Further matplotlib rc settings, applied after :data:`READING_RC`.
    """
    import matplotlib.pyplot as plt

    plt.rcParams.update({**READING_RC, **(extra_rc or {})})
    return plt


_UNDEFORMED, _DEFORMED, _MICROSCOPE = "0.65", "C0", "gold"


def _to_plot(xyz):
    """Model axes (y up) to matplotlib 3-D axes (z up): (x, y, z) -> (x, z, y)."""
    xyz = np.asarray(xyz)
    return xyz[..., 0], xyz[..., 2], xyz[..., 1]


def _style_3d(ax, positions, margin_m: float = 0.3, ticks: int = 3, labels: bool = True, zoom: float = 1.15):
    """Equal-aspect limits around ``positions``, few ticks, readable tick labels."""
    from matplotlib.ticker import MaxNLocator

    low, high = positions.min(axis=0) - margin_m, positions.max(axis=0) + margin_m
    span = (high - low).max() / 2
    centre = (low + high) / 2
    ax.set_xlim(centre[0] - span, centre[0] + span)
    ax.set_ylim(centre[2] - span, centre[2] + span)
    ax.set_zlim(0, 2 * span)
    ax.set_box_aspect((1, 1, 1), zoom=zoom)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(ticks))
    ax.tick_params(labelsize=TICK_PT, pad=-1)
    if labels:
        ax.set_xlabel("x [m]", fontsize=LABEL_PT, labelpad=-4)
        ax.set_ylabel("z [m]", fontsize=LABEL_PT, labelpad=-4)
        ax.set_zlabel("y [m]", fontsize=LABEL_PT, labelpad=-4)
    ax.view_init(elev=20, azim=-60)
    ax.set_facecolor((1, 1, 1, 0))  # do not hide the neighbouring panel's axis labels


def _screen(ax, xyz):
    """Display coordinates (points of the figure) of model-axes positions on a 3-D axes."""
    from mpl_toolkits.mplot3d import proj3d

    x, y, z = _to_plot(np.atleast_2d(xyz))
    px, py, _ = proj3d.proj_transform(x, y, z, ax.get_proj())
    return np.column_stack([px, py])


def _label(ax, xyz, text, offset_pts, **style):
    """Text at a model-axes position, shifted by ``offset_pts`` (points) on the page."""
    from mpl_toolkits.mplot3d import proj3d

    x, y, z = _to_plot(np.asarray(xyz, dtype=float))
    px, py, _ = proj3d.proj_transform(x, y, z, ax.get_proj())
    style = {"ha": "center", "va": "center", **style}
    return ax.annotate(text, (px, py), xycoords="data", xytext=offset_pts, textcoords="offset points", **style)


def draw_stand(
    ax,
    positions,
    *,
    color=_UNDEFORMED,
    lw: float = 3.0,
    joints: bool = True,
    links: bool = False,
    microscope: bool = True,
    fontsize: float = LABEL_PT,
):
    """Draw the chain O-A-B-C-D (and the microscope's centre of mass) on a 3-D axes.

    Call after the axes' limits and view are set (:func:`_style_3d`): the labels are placed
    on the page, beside the projected joints and links, so that they do not cover the chain.

    Parameters
    ----------
    positions : (len(POINTS), 3) array
        Point positions [m] in model axes (rows ``POINTS``).
    joints, links : bool
        Label the joints O, A, B, C, D / name the links Base, Support, Arm, Yoke.
    microscope : bool
        Mark the microscope's centre of mass (yellow).
    ax : mpl_toolkits.mplot3d.Axes3D
        The 3-D axes drawn on.
    color : color
        Colour of the links.
    lw : float
        Line width of the links [pt].
    fontsize : float
        Size of the labels [pt].
    """
    positions = np.asarray(positions, dtype=float)
    chain = positions[_CHAIN_INDEX]
    (line,) = ax.plot(*_to_plot(chain), color=color, lw=lw, marker="o", ms=4, solid_capstyle="round")
    dot = (
        ax.scatter(*_to_plot(chain[-1:]), color=_MICROSCOPE, edgecolor="0.3", s=70, zorder=5, depthshade=False)
        if microscope
        else None
    )
    if not (joints or links):
        return line, dot
    screen = _screen(ax, chain[:5])
    centre = screen.mean(axis=0)
    if joints:
        for k, name in enumerate(JOINT_LABELS):
            # Away from the neighbouring links: opposite to the mean direction to them.
            near = [screen[j] - screen[k] for j in (k - 1, k + 1) if 0 <= j < 5]
            away = -np.mean([v / (np.linalg.norm(v) + 1e-12) for v in near], axis=0)
            if np.linalg.norm(away) < 0.3:
                away = np.array([-(near[0][1]), near[0][0]])
            away = away / (np.linalg.norm(away) + 1e-12)
            _label(ax, chain[k], name, tuple(away * 9), fontsize=fontsize, fontweight="bold")
    if links:
        for k, (name, _, _) in enumerate(LINKS):
            along = screen[k + 1] - screen[k]
            normal = np.array([-along[1], along[0]]) / (np.linalg.norm(along) + 1e-12)
            middle = (screen[k] + screen[k + 1]) / 2
            if normal @ (middle - centre) < 0:  # outwards, away from the stand's middle
                normal = -normal
            _label(
                ax,
                (chain[k] + chain[k + 1]) / 2,
                name,
                tuple(normal * 14),
                fontsize=fontsize,
                color="0.3",
                style="italic",
            )
    return line, dot


def plot_stand(ax, result, title: str | None = None, links: bool = True):
    """The undeformed stand of a result (its configuration) on a 3-D axes, joints labelled
    and links named; positions from the model's own kinematics
    (:meth:`StandMatrices.point_positions`).

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
        The 3-D axes drawn on.
    result : Result
        An evaluated design (its configuration is drawn).
    title : str, optional
        Title of the panel.
    links : bool
        Name the links.
    """
    positions = result.matrices.point_positions()
    _style_3d(ax, positions)
    draw_stand(ax, positions, color="C0", joints=True, links=links)
    gx, gy, gz = _to_plot(positions[POINTS.index("O")])
    ax.plot([gx - 0.3, gx + 0.3], [gy, gy], [gz, gz], color="0.3", lw=2)
    if title:
        ax.set_title(title, fontsize=TITLE_PT)
    return ax


#: Colours of the three spring axes of a joint (as the book's stiffness figures: x red, y blue,
#: z magenta).
SPRING_AXIS_COLOURS = {"x": "tab:red", "y": "tab:blue", "z": "m"}
_LOAD_COLOUR = "tab:green"
_STAND = "0.3"


@dataclass(frozen=True)
class StandGeometry:
    """Where the stand's parts are, in one configuration (model axes, y up; SI units): the
    numbers a drawing of the stand needs, computed apart from drawing it.

    Parameters
    ----------
    points : dict of str to (3,) ndarray
        Equilibrium positions [m] of the points of :data:`POINTS` (joints O-D, the centres
        of mass of the links and of the microscope).
    chain : (6, 3) ndarray
        The positions [m] of :data:`CHAIN` in order (O, A, B, C, D, microscope).
    spring_axes : dict of str to (3, 3) ndarray
        For each joint O, A, B, C the world directions (rows) of its three torsional
        springs, about its x, y and z rotation.
    force_n : (3,) ndarray
        The held force at the microscope [N] (model axes).
    force_point_m : (3,) ndarray
        Where it acts [m]: the microscope's centre of mass.
    """

    points: dict
    chain: np.ndarray
    spring_axes: dict
    force_n: np.ndarray
    force_point_m: np.ndarray

    def body_middle(self, k: int) -> np.ndarray:
        """Middle [m] of link ``k`` of :data:`LINKS`.

        Parameters
        ----------
        k : int
            The link: 0 Base, 1 Support, 2 Arm, 3 Yoke.
        """
        return (self.chain[k] + self.chain[k + 1]) / 2


def stand_geometry(result) -> StandGeometry:
    """The geometry of :class:`StandGeometry` for an evaluated design, from the model's own
    kinematics: the point positions (:meth:`StandMatrices.point_positions`) and the world
    directions of the joint rotations (:meth:`StandMatrices.spring_axes`).

    Parameters
    ----------
    result : Result
        An evaluated design (its configuration is the one described).
    """
    from microscope_support.model.naming import AXES, COORDINATES, JOINTS

    positions = np.asarray(result.matrices.point_positions(), dtype=float)
    axes = np.asarray(result.matrices.spring_axes(), dtype=float)
    springs = {}
    for joint in JOINTS:
        rows = [axes[:, COORDINATES.index(f"{joint}{a}")] for a in AXES]
        springs[joint] = np.array([r / (np.linalg.norm(r) or 1.0) for r in rows])
    return StandGeometry(
        points={name: positions[i] for i, name in enumerate(POINTS)},
        chain=positions[_CHAIN_INDEX],
        spring_axes=springs,
        force_n=np.asarray(result.force_n, dtype=float),
        force_point_m=positions[POINTS.index("Microscope")],
    )


def configuration_title(configuration) -> str:
    """ "1: axes 1, 2 at 90°, axis 3 at 0°": a configuration of Table 2.1 by its angles
    (the thesis's sign: axes 1 and 2 turned by the negative of the model's angle).

    Parameters
    ----------
    configuration : int
        A configuration number (:func:`configuration_numbers`).
    """
    from microscope_support.model.matrices import configuration_angles

    angles = configuration_angles(configuration)
    a12 = -np.degrees(angles["axis1"])
    a3 = np.degrees(angles["axis3"])
    sign = "+" if a3 > 0 else ("\N{MINUS SIGN}" if a3 < 0 else "")
    return f"{configuration}: axes 1, 2 at {a12:.0f}°, axis 3 at {sign}{abs(a3):.0f}°"


def _arrow(ax, start, direction, length, **style):
    """A 3-D arrow from ``start`` (model axes) along ``direction`` of ``length`` [m]."""
    x, y, z = _to_plot(np.asarray(start, dtype=float))
    u, v, w = _to_plot(np.asarray(direction, dtype=float) * length)
    return ax.quiver(x, y, z, u, v, w, arrow_length_ratio=0.3, **style)


def _draw_annotated(ax, geometry: StandGeometry, axis_m: float = 0.24):
    """The stand of ``geometry`` with its bodies named, joints labelled, each joint's three
    spring axes and the load at the microscope."""
    chain = geometry.chain
    draw_stand(ax, geometry_positions(geometry), color=_STAND, lw=3.5, joints=True, links=True)
    gx, gy, gz = _to_plot(geometry.points["O"])
    ax.plot([gx - 0.35, gx + 0.35], [gy, gy], [gz, gz], color="0.3", lw=2.5)
    for joint, directions in geometry.spring_axes.items():
        for name, direction in zip("xyz", directions):
            _arrow(ax, geometry.points[joint], direction, axis_m, color=SPRING_AXIS_COLOURS[name], lw=1.4)
    force = geometry.force_n
    size = np.linalg.norm(force)
    if size > 0:
        _arrow(ax, geometry.force_point_m, force / size, 0.3, color=_LOAD_COLOUR, lw=2.2)
        tip = geometry.force_point_m + force / size * 0.34
        components = ", ".join(
            f"F{a} = {v:.0f} N".replace("-", "\N{MINUS SIGN}") for a, v in zip("xyz", force) if v != 0
        )
        _label(ax, tip, f"load {components}", (-8, -10), fontsize=LABEL_PT, color=_LOAD_COLOUR, ha="right")
    _label(ax, chain[-1], "microscope", (-12, 4), fontsize=LABEL_PT, color="0.25", style="italic", ha="right")


def geometry_positions(geometry: StandGeometry) -> np.ndarray:
    """The (len(POINTS), 3) position array [m] of a :class:`StandGeometry` (rows ``POINTS``)."""
    return np.array([geometry.points[name] for name in POINTS])


def plot_stand_overview(results, main=None, titles=None, width_in: float = 7.6):
    """A drawing of the stand: one configuration large, with the bodies Base, Support, Arm
    and Yoke named, the microscope (yellow), the joints O-A-B-C (and the mount D), the three
    torsional spring axes of each joint and the load at the microscope; below it every
    configuration of ``results`` small. All geometry from :func:`stand_geometry`.

    Parameters
    ----------
    results : mapping of int to Result
        Evaluated designs by configuration number (e.g. the six of Table 2.1).
    main : int, optional
        The configuration drawn large (default the first of ``results``).
    titles : mapping of int to str, optional
        Titles of the small panels (default :func:`configuration_title`).
    width_in : float
        Width of the figure [inch].

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    results = dict(results)
    if not results:
        raise ValueError("results is empty: give at least one configuration's Result")
    main = next(iter(results)) if main is None else main
    if main not in results:
        raise ValueError(f"main configuration {main!r} is not one of {sorted(results)}")
    titles = dict(titles or {})
    geometries = {c: stand_geometry(r) for c, r in results.items()}
    small = list(results)
    columns = min(3, len(small))
    rows = -(-len(small) // columns)
    main_in, small_in = 4.4, 1.75
    fig = plt.figure(figsize=(width_in, main_in + small_in * rows))
    grid = fig.add_gridspec(
        1 + rows,
        columns,
        height_ratios=[main_in] + [small_in] * rows,
        left=0.0,
        right=1.0,
        bottom=0.0,
        top=0.97,
        hspace=0.22,
        wspace=0.02,
    )
    ax = fig.add_subplot(grid[0, :], projection="3d")
    everything = np.vstack([geometry_positions(g) for g in geometries.values()])
    _style_3d(ax, geometry_positions(geometries[main]), margin_m=0.2, zoom=1.2)
    _draw_annotated(ax, geometries[main])
    ax.set_title(f"Configuration {configuration_title(main)}", fontsize=TITLE_PT)
    handles = [
        Line2D([], [], color=SPRING_AXIS_COLOURS[a], lw=2, label=f"spring about {a}: TO{a}, TA{a}, TB{a}, TC{a}")
        for a in "xyz"
    ]
    handles.append(Line2D([], [], color=_LOAD_COLOUR, lw=2.5, label="load, held then released"))
    fig.legend(
        handles=handles,
        loc="upper left",
        bbox_to_anchor=(0.0, 0.96),
        fontsize=LABEL_PT,
        frameon=False,
        title="torsional springs of the joints O, A, B, C",
        title_fontsize=LABEL_PT,
        alignment="left",
    )
    for k, c in enumerate(small):
        sub = fig.add_subplot(grid[1 + k // columns, k % columns], projection="3d")
        _style_3d(sub, everything, margin_m=0.05, labels=False, zoom=1.45)
        sub.set_axis_off()
        draw_stand(sub, geometry_positions(geometries[c]), color=_STAND, joints=False, links=False, lw=2.5)
        gx, gy, gz = _to_plot(geometries[c].points["O"])
        sub.plot([gx - 0.3, gx + 0.3], [gy, gy], [gz, gz], color="0.3", lw=2)
        sub.set_title(titles.get(c, configuration_title(c)), fontsize=LABEL_PT, pad=0)
    return fig


def mode_number_text(result, mode: int) -> str:
    """ "Mode k: f Hz, damping ratio z %" (or "overdamped") of mode ``mode``: row ``mode`` of
    ``result.modes`` (1-based, Adams's order by damped frequency, overdamped modes included).

    Parameters
    ----------
    result : Result
        An evaluated design.
    mode : int
        1-based mode number (numbering above).
    """
    row = result.modes.iloc[result.check_mode(mode) - 1]
    f = f"{row['undamped_natural_frequency_hz']:#.3g}".rstrip(".")
    z = float(row["damping_ratio"])
    if z >= 1:
        return f"Mode {mode}: {f} Hz, overdamped (ζ = {z:.2f})"
    return f"Mode {mode}: {f} Hz, ζ = {100 * z:.1f} %"


def mode_description(result, mode: int, springs: int = 2) -> str:
    """A line of words on mode ``mode`` (the numbering of :func:`mode_number_text`): where
    the microscope moves and which joint springs hold most of the mode's strain energy,
    e.g. "microscope along z (horizontal); springs TAy 61 %, TOy 22 %".

    The direction is the largest component of the microscope's modal displacement (model
    axes, y vertical); the energy share of spring i is K_ii |q_i|^2 over the sum, with q the
    mode's (complex) joint rotations.

    Parameters
    ----------
    result : Result
        An evaluated design.
    mode : int
        1-based mode number.
    springs : int
        How many springs to name.
    """
    from microscope_support.model.naming import STIFFNESS_NAMES

    index = result.check_mode(mode) - 1
    _, _, shapes = result.mode_shapes
    q = np.asarray(shapes[:, index])
    energy = np.diag(result.matrices.stiffness) * np.abs(q) ** 2
    share = energy / energy.sum() if energy.sum() > 0 else energy
    top = [i for i in np.argsort(share)[::-1][:springs] if share[i] >= 0.05]
    strain = ", ".join(f"{STIFFNESS_NAMES[i]} {100 * share[i]:.0f} %" for i in top)
    u = np.abs(np.einsum("pij,j->pi", result.matrices.point_jacobians, q))
    microscope = u[POINTS.index("Microscope")]
    if microscope.max() < 0.1 * u.max():
        where = "microscope nearly still"
    else:
        k = int(np.argmax(microscope))
        where = f"microscope along {'xyz'[k]} ({'vertical' if k == 1 else 'horizontal'})"
    return f"{where}; springs {strain}"


def _is_overdamped(result, mode: int) -> bool:
    return bool(result.modes.iloc[result.check_mode(mode) - 1]["damping_ratio"] >= 1)


def _complex_pattern(result, mode: int) -> np.ndarray:
    """(len(POINTS), 3) complex displacement pattern of mode ``mode`` (the numbering of
    ``result.modes``), largest point displacement 1."""
    _, _, shapes = result.mode_shapes
    u = np.einsum("pij,j->pi", result.matrices.point_jacobians, shapes[:, mode - 1])
    return u / np.max(np.abs(u))


def plot_mode_shape(
    ax, result, mode: int, scale_m: float = 0.25, title: str | None = None, joints: bool = True, labels: bool = True
):
    """Undeformed (grey) and deformed (blue) stand of one mode on a 3-D axes.

    ``mode`` is 1-based, row ``mode`` of ``result.modes`` (Adams's order by damped frequency,
    the package's one mode numbering; overdamped modes included). The deformation is scaled so that the largest point
    displacement is ``scale_m``. An overdamped mode does not oscillate: the panel draws the
    stand and says so.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
        The 3-D axes drawn on.
    result : Result
        An evaluated design.
    mode : int
        1-based mode number (numbering above).
    scale_m : float
        Largest point displacement of the drawn deformation [m].
    title : str, optional
        Title of the panel (default the mode's frequency and damping).
    joints : bool
        Label the joints.
    labels : bool
        Label the axes.
    """
    positions = result.matrices.point_positions()
    _style_3d(ax, positions, labels=labels)
    draw_stand(ax, positions, color=_UNDEFORMED, joints=joints, microscope=False)
    if _is_overdamped(result, mode):
        x, y, z = _to_plot(positions[POINTS.index("C")])
        ax.text(x, y, z + 0.35, "overdamped:\nno oscillation", fontsize=LABEL_PT, ha="center", color="C3")
    else:
        u = _complex_pattern(result, mode).real
        draw_stand(ax, positions + u / np.max(np.abs(u)) * scale_m, color=_DEFORMED, joints=False)
    if title is None:
        title = mode_number_text(result, mode) + "\n" + mode_description(result, mode).replace("; ", "\n")
    ax.set_title(title, fontsize=LABEL_PT, linespacing=1.15)
    return ax


def mode_shape_grid(result, modes, columns: int = 3, width_in: float = 7.6, scale_m: float = 0.25):
    """A figure of several modes of one result, ``columns`` panels a row (joints labelled on
    each). ``modes``: 1-based mode numbers (see :func:`plot_mode_shape`).

    Parameters
    ----------
    result : Result
        An evaluated design.
    modes : sequence of int
        1-based mode numbers (as :func:`plot_mode_shape`).
    columns : int
        Panels per row.
    width_in : float
        Width of the figure [inch].
    scale_m : float
        Largest point displacement of each drawn deformation [m].
    """
    fig, _ = _mode_panels(
        result, list(modes), columns, width_in, scale_m, right=0.95, bottom=0.02, wspace=0.18, gap=0.05
    )
    return fig


def _mode_panels(result, modes, columns, width_in, scale_m, *, right, bottom, wspace, gap, **figure):
    """The figure of :func:`mode_shape_grid` and :func:`animate_modes`: one 3-D panel a mode,
    ``columns`` a row; returns it and its axes. ``right``, ``bottom``, ``wspace``: the
    subplot margins; ``gap``: added to the room of the titles between rows (a fraction of a
    panel); ``figure``: passed to :func:`matplotlib.pyplot.figure`."""
    import matplotlib.pyplot as plt

    columns = max(1, min(columns, len(modes)))
    rows = -(-len(modes) // columns)
    panel = width_in / columns
    title_in = 0.62  # three lines of 9 pt: the mode's frequency and damping, then its words
    height = rows * (panel * 0.95 + title_in)
    fig = plt.figure(figsize=(width_in, height), **figure)
    fig.subplots_adjust(
        left=0.02, right=right, bottom=bottom, top=1 - title_in / height, wspace=wspace, hspace=title_in / panel + gap
    )
    axes = []
    for k, mode in enumerate(modes):
        ax = fig.add_subplot(rows, columns, k + 1, projection="3d")
        plot_mode_shape(ax, result, mode, scale_m=scale_m, labels=True)
        axes.append(ax)
    return fig, axes


#: The player's button icons as plain characters: matplotlib's ``to_jshtml`` links Font
#: Awesome from a CDN, which an offline book cannot load.
_PLAYER_ICONS = """<style>
.animation .fa {font-style: normal; font-family: inherit; display: inline-block; min-width: 1em;}
.animation .fa-flip-horizontal {transform: scaleX(-1);}
.animation .fa-play::before {content: "\\25B6";}
.animation .fa-pause::before {content: "\\275A\\275A";}
.animation .fa-step-forward::before {content: "\\203A";}
.animation .fa-step-backward::before {content: "\\2039";}
.animation .fa-fast-forward::before {content: "\\21E5";}
.animation .fa-fast-backward::before {content: "\\21E4";}
.animation .fa-plus::before {content: "+";}
.animation .fa-minus::before {content: "\\2212";}
</style>"""
_CDN_LINK = re.compile(r"<link[^>]*href=\"https?://[^\"]*\"[^>]*>", re.S)


class AnimationOutput:
    """An animation for the book: plays in the HTML (matplotlib's ``to_jshtml``, self-contained:
    no internet needed, the player's icons are plain characters) and shows its first frame as
    a still in formats that cannot play it (PDF).

    Parameters
    ----------
    animation : matplotlib.animation.Animation
        The animation.
    still_png : bytes
        Its first frame as a PNG image.
    description : str
        Plain-text description (the alternative text).
    """

    def __init__(self, animation, still_png: bytes, description: str):
        import html as html_module

        # Each saved frame is drawn by its savefig; the extra draw_idle after every frame
        # (meant for a screen) would draw it twice, so it is a no-op while the frames are saved.
        figure = getattr(animation, "_fig", None)  # matplotlib keeps the animated figure there
        canvas = getattr(figure, "canvas", None)
        if canvas is not None:
            canvas.draw_idle = lambda *args, **kwargs: None
        try:
            jshtml = animation.to_jshtml(default_mode="loop")
        finally:
            if canvas is not None:
                del canvas.draw_idle
        player = _CDN_LINK.sub(lambda _: _PLAYER_ICONS, jshtml)
        # the player's frames say what they show (matplotlib's <img> has no alt text)
        alt = html_module.escape(description, quote=True)
        self.html = re.sub(r"<img id=\"_anim_img", lambda _: f'<img alt="{alt}" id="_anim_img', player)
        self.png = still_png
        self.description = description

    def _repr_mimebundle_(self, include=None, exclude=None):
        return {
            "text/html": self.html,
            "image/png": base64.b64encode(self.png).decode("ascii"),
            "text/plain": self.description,
        }


def animate_modes(
    result,
    modes=(1, 2, 3, 4),
    frames: int = 12,
    columns: int = 2,
    width_in: float = 6.4,
    scale_m: float = 0.25,
    dpi: int = 96,
) -> AnimationOutput:
    """An animation of several modes of one result, one panel each, each mode through one
    period in ``frames`` frames (so the modes' periods are not to scale); overdamped modes
    stand still. Returns an :class:`AnimationOutput` (HTML player and a still).

    Parameters
    ----------
    result, modes, columns, width_in, scale_m
        As for :func:`mode_shape_grid`.
    frames : int
        Frames per period.
    dpi : int
        Resolution of the frames [dots per inch].
    """
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation

    modes = list(modes)
    fig, axes = _mode_panels(
        result, modes, columns, width_in, scale_m, right=0.93, bottom=0.03, wspace=0.2, gap=0.08, dpi=dpi
    )
    positions = result.matrices.point_positions()
    moving = []
    for ax, mode in zip(axes, modes):
        if not _is_overdamped(result, mode):
            line, dot = ax.lines[1], ax.collections[-1]
            moving.append((line, dot, _complex_pattern(result, mode)[_CHAIN_INDEX] * scale_m))
    chain = positions[_CHAIN_INDEX]

    def update(frame):
        phase = np.exp(2j * np.pi * frame / frames)
        artists = []
        for line, dot, pattern in moving:
            x, y, z = _to_plot(chain + (pattern * phase).real)
            line.set_data_3d(x, y, z)
            dot._offsets3d = (x[-1:], y[-1:], z[-1:])
            artists += [line, dot]
        return artists

    animation = FuncAnimation(fig, update, frames=frames, interval=100, blit=False)
    update(0)
    still = io.BytesIO()
    fig.savefig(still, format="png", dpi=dpi)
    output = AnimationOutput(
        animation,
        still.getvalue(),
        f"Animation of modes {', '.join(map(str, modes))} ({frames} frames a period): three-dimensional "
        "drawings of the stand, one per mode, at rest in grey and moving through one period of the "
        "mode's shape in blue",
    )
    plt.close(fig)
    return output


def plot_release_response(ax, result, component: str = "z", label: str | None = None, **style):
    """Displacement of the microscope [mm] in one direction over time (thesis Figures 2.4, 2.5).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes drawn on.
    result : Result
        An evaluated design.
    component : {"x", "y", "z"}
        Direction of the displacement (model axes; y vertical).
    label : str, optional
        Legend label of the line.
    **style
        Further keywords for ``ax.plot`` (colour, line style, ...).
    """
    if component not in ("x", "y", "z"):
        raise ValueError(f"component {component!r} is not one of 'x', 'y', 'z'")
    response = result.response()
    k = "xyz".index(component)
    ax.plot(response.time_s, response.displacement[k] * 1e3, label=label, **style)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"{component} [mm]")
    return ax
