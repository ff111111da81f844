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

import numpy as np

from microscope_support.model.matrices import POINTS
from microscope_support.model.naming import BODIES

__all__ = [
    "CHAIN",
    "LINKS",
    "mode_number_text",
    "draw_stand",
    "plot_stand",
    "plot_mode_shape",
    "mode_shape_grid",
    "animate_modes",
    "AnimationOutput",
    "plot_release_response",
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
        ax.set_xlabel("x (m)", fontsize=LABEL_PT, labelpad=-4)
        ax.set_ylabel("z (m)", fontsize=LABEL_PT, labelpad=-4)
        ax.set_zlabel("y (m)", fontsize=LABEL_PT, labelpad=-4)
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
    return ax.annotate(
        text,
        (px, py),
        xycoords="data",
        xytext=offset_pts,
        textcoords="offset points",
        ha="center",
        va="center",
        **style,
    )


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
    ax.set_title(title or mode_number_text(result, mode), fontsize=TITLE_PT)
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
    import matplotlib.pyplot as plt

    modes = list(modes)
    columns = max(1, min(columns, len(modes)))
    rows = -(-len(modes) // columns)
    panel = width_in / columns
    fig = plt.figure(figsize=(width_in, panel * rows * 1.12))
    fig.subplots_adjust(left=0.0, right=0.96, bottom=0.01, top=1 - 0.3 / (panel * rows), wspace=0.08, hspace=0.22)
    for k, mode in enumerate(modes):
        ax = fig.add_subplot(rows, columns, k + 1, projection="3d")
        plot_mode_shape(ax, result, mode, scale_m=scale_m, labels=False)
    return fig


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
        # Each saved frame is drawn by its savefig; the extra draw_idle after every frame
        # (meant for a screen) would draw it twice, so it is a no-op while the frames are saved.
        figure = getattr(animation, "_fig", None)  # matplotlib keeps the animated figure there
        canvas = getattr(figure, "canvas", None)
        if canvas is not None:
            canvas.draw_idle = lambda *args, **kwargs: None
        try:
            html = animation.to_jshtml(default_mode="loop")
        finally:
            if canvas is not None:
                del canvas.draw_idle
        self.html = _CDN_LINK.sub(lambda _: _PLAYER_ICONS, html)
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
    result : Result
        An evaluated design.
    modes : sequence of int
        1-based mode numbers (as :func:`plot_mode_shape`).
    frames : int
        Frames per period.
    columns : int
        Panels per row.
    width_in : float
        Width of the figure [inch].
    scale_m : float
        Largest point displacement of each drawn deformation [m].
    dpi : int
        Resolution of the frames [dots per inch].
    """
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation

    modes = list(modes)
    columns = max(1, min(columns, len(modes)))
    rows = -(-len(modes) // columns)
    panel = width_in / columns
    fig = plt.figure(figsize=(width_in, panel * rows * 1.15), dpi=dpi)
    fig.subplots_adjust(left=0.0, right=0.96, bottom=0.04, top=1 - 0.3 / (panel * rows), wspace=0.08, hspace=0.22)
    positions = result.matrices.point_positions()
    moving = []
    for k, mode in enumerate(modes):
        ax = fig.add_subplot(rows, columns, k + 1, projection="3d")
        plot_mode_shape(ax, result, mode, scale_m=scale_m, labels=False)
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
        animation, still.getvalue(), f"Animation of modes {', '.join(map(str, modes))} ({frames} frames a period)"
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
    ax.set_xlabel("time (s)")
    ax.set_ylabel(f"{component} (mm)")
    return ax
