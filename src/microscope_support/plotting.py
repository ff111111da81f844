"""Figures of the book (matplotlib). The notebooks call these; they hold no model logic."""
from __future__ import annotations

import numpy as np

from microscope_support.model.matrices import POINTS

#: The chain drawn as the stand: O - A - B - C - D - microscope.
CHAIN = ("O", "A", "B", "C", "D", "Microscope")
_CHAIN_INDEX = [POINTS.index(p) for p in CHAIN]


def _to_plot(xyz):
    """Adams axes (y up) to matplotlib 3-D axes (z up): (x, y, z) -> (x, z, y)."""
    xyz = np.asarray(xyz)
    return xyz[..., 0], xyz[..., 2], xyz[..., 1]


def mode_point_displacements(result, mode: int) -> np.ndarray:
    """(len(POINTS), 3) real displacement pattern [m per unit rotation] of a mode
    (index in ascending frequency), at the phase of its largest entry."""
    _, _, shapes = result.mode_shapes
    u = np.einsum("pij,j->pi", result.matrices.point_jacobians, shapes[:, mode])
    return u.real


def plot_mode_shape(ax, result, mode: int, scale_m: float = 0.25, title: str | None = None):
    """Undeformed (grey) and deformed (blue) stand of one mode on a 3-D axes.

    The deformation is scaled so that the largest point displacement is ``scale_m``.
    """
    positions = result.matrices.point_positions()
    u = mode_point_displacements(result, mode)
    u = u / np.max(np.abs(u)) * scale_m
    chain = positions[_CHAIN_INDEX]
    ax.plot(*_to_plot(chain), color="0.6", lw=3, marker="o", ms=4, label="undeformed")
    ax.plot(*_to_plot(chain + u[_CHAIN_INDEX]), color="C0", lw=3, marker="o", ms=4, label="mode")
    ax.scatter(*_to_plot(chain[-1:] + u[_CHAIN_INDEX][-1:]), color="gold", s=60, zorder=5)
    freq, zeta, _ = result.mode_shapes
    ax.set_title(title or f"mode {mode + 1}: {freq[mode]:.2f} Hz, {zeta[mode] * 100:.1f} %")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.set_zlabel("y [m]")
    ax.set_box_aspect((1, 1, 1))
    lim = np.array([positions.min(axis=0) - 0.35, positions.max(axis=0) + 0.35])
    span = (lim[1] - lim[0]).max() / 2
    centre = lim.mean(axis=0)
    ax.set_xlim(centre[0] - span, centre[0] + span)
    ax.set_ylim(centre[2] - span, centre[2] + span)
    ax.set_zlim(0, 2 * span)
    ax.view_init(elev=20, azim=-60)
    return ax


def animate_mode(result, mode: int = 0, frames: int = 16, scale_m: float = 0.25):
    """A matplotlib animation of one mode (one period, undamped), for ``to_jshtml``."""
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation

    fig = plt.figure(figsize=(4, 4), dpi=72)
    ax = fig.add_subplot(projection="3d")
    positions = result.matrices.point_positions()[_CHAIN_INDEX]
    _, _, shapes = result.mode_shapes
    u_complex = np.einsum("pij,j->pi", result.matrices.point_jacobians, shapes[:, mode])[_CHAIN_INDEX]
    u_complex = u_complex / np.max(np.abs(u_complex)) * scale_m
    plot_mode_shape(ax, result, mode, scale_m)
    line = ax.lines[1]
    dot = ax.collections[0]

    def update(k):
        deformed = positions + (u_complex * np.exp(2j * np.pi * k / frames)).real
        x, y, z = _to_plot(deformed)
        line.set_data_3d(x, y, z)
        dot._offsets3d = (x[-1:], y[-1:], z[-1:])
        return line, dot

    anim = FuncAnimation(fig, update, frames=frames, interval=80, blit=False)
    plt.close(fig)
    return anim


def plot_release_response(ax, result, component: str = "z", label: str | None = None, **style):
    """Displacement of the microscope [mm] in one direction over time (Figures 2.4, 2.5)."""
    response = result.response()
    k = "xyz".index(component)
    ax.plot(response.time_s, response.displacement[k] * 1e3, label=label, **style)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"microscope displacement {component} [mm]")
    return ax
