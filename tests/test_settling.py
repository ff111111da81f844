"""Tests of microscope_support.dynamics.settling: the release modes and the settling-time
definitions, including the designs where a definition has no answer (issue 13).

Exact references: a single mode (eq. 1.4.1 and the exponential of an overdamped mode), and a
what-if design at the edge of the allowed ranges (TAy = 1e-3 N m/rad with a 0.5 kg
microscope: the first mode is overdamped and almost static, no oscillating mode reaches the
2 % band, and the response does not settle within the simulated window).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from microscope_support import load_design
from microscope_support.damper import stand_damper
from microscope_support.dynamics import metrics, settling

SOFT = {"TAy": 1.0e-3, "Mmic": 0.5, "Fz": -5.0e-5}  # a force inside the linear range


def _one_dof(omega: float, zeta: float) -> settling.ReleaseModes:
    return settling.release_modes(
        np.eye(1), np.array([[2 * zeta * omega]]), np.array([[omega**2]]), np.array([1e-3]), np.array([1.0])
    )


def test_overdamped_mode_envelope_is_the_exponential_even_when_very_slow():
    """A strongly overdamped one-DOF system releases as a sum of two exponentials; with
    zeta = 50 the slow one dominates: the envelope time equals the exact last crossing of the
    band by x(t)/x0 (found by bisection on the closed form, 1e-6 relative), also when it is
    10^5 s (the sampling then adapts instead of taking 5e6 samples)."""
    for omega in (10.0, 1e-3):
        zeta = 50.0
        modes = _one_dof(omega, zeta)
        assert modes.eigenvalues.size == 2 and not modes.underdamped.any()
        s1, s2 = -modes.eigenvalues.real
        a1, a2 = modes.amplitudes.real / modes.initial_displacement_m
        lo, hi = 0.0, 100 * math.log(50) / min(s1, s2)
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if abs(a1 * math.exp(-s1 * mid) + a2 * math.exp(-s2 * mid)) > 0.02 else (lo, mid)
        assert settling.envelope_settling_time(modes) == pytest.approx(hi, rel=1e-6)


def test_single_underdamped_mode_definitions_agree():
    """One oscillating mode: the eq. 1.4.1 definitions and the envelope time all equal eq. 1.4.1
    (1e-6 s); the mode participates and the first mode is the slowest."""
    omega, zeta = 2 * math.pi * 2.89, 0.026
    modes = _one_dof(omega, zeta)
    table = settling.release_table(modes)
    expected = metrics.settling_time(omega, zeta)
    assert settling.participating_mode(table, "damping_ratio") == 0
    assert settling.first_mode_is_slowest(table)
    assert table.loc[0, "eq_1_4_1_s"] == pytest.approx(expected, abs=1e-9)
    assert settling.envelope_settling_time(modes) == pytest.approx(expected, abs=1e-6)


def test_first_mode_that_is_not_the_slowest():
    """Two uncoupled modes, the first (1 Hz, 30 % damping) fast, the second (3 Hz, 1 %) slow,
    both released: the slowest participating mode is the second; the first is not the slowest."""
    w = 2 * math.pi * np.array([1.0, 3.0])
    z = np.array([0.30, 0.01])
    modes = settling.release_modes(
        np.eye(2), np.diag(2 * z * w), np.diag(w**2), np.array([1e-3, 1e-3]), np.array([1.0, 1.0])
    )
    table = settling.release_table(modes)
    assert settling.first_underdamped_mode(table) == 0
    assert settling.participating_mode(table, "decay_rate_per_s") == 1
    assert not settling.first_mode_is_slowest(table)
    assert table.loc[1, "eq_1_4_1_s"] == pytest.approx(metrics.settling_time(w[1], z[1]), rel=1e-9)


@pytest.fixture(scope="module")
def soft():
    return load_design().with_values(SOFT)


def test_definitions_without_an_answer_are_nan_or_inf(soft):
    """The soft what-if: the first mode is overdamped (a real eigenvalue), no oscillating mode
    reaches the band (nan for the definitions that pick one), the envelope leaves the band only
    after the simulated window (and is followed there) - with and without the damper; eq. 1.4.1 on the first
    underdamped mode is still a number (the thesis's definition), and the first mode is not the
    slowest."""
    for result in (stand_damper.without_damper(soft, 4), stand_damper.evaluate_with_damper(soft, 4)):
        table = result.release_table
        assert not table.loc[0, "underdamped"] and table.loc[0, "participating"]
        assert settling.participating_mode(table) is None
        assert math.isnan(result.settling_time("least_damped_participating"))
        assert math.isnan(result.settling_time("slowest_participating"))
        raw = settling.envelope_settling_time(result.release_modes)
        assert raw > settling.simulated_window_s(result) == pytest.approx(14.99, abs=1e-12)
        # followed past the window (issue 16): the envelope's own time, not inf
        assert result.settling_time("envelope") == raw and math.isfinite(raw)
        assert math.isfinite(result.settling_time("first_mode"))
        assert not result.first_mode_is_slowest


def test_performance_table_and_means_of_the_soft_design(soft):
    """performance_table does not raise for the soft design; a mean over configurations is nan
    where a definition is not defined in some configuration (never silently skipped)."""
    table = stand_damper.performance_table(soft, None, [1, 4])
    means = stand_damper.mean_settling_times(table)
    assert math.isnan(means["least_damped_participating"])
    assert means["envelope"] > settling.default_window_s() and math.isfinite(means["envelope"])
    assert math.isfinite(means["first_mode"])
    assert not table["first_mode_is_slowest"].any()


def test_window_and_bad_input():
    assert settling.default_window_s() == pytest.approx(20.0 - 5.01, abs=1e-12)
    assert settling.within_window(3.0, 14.99) == 3.0 and settling.within_window(15.0, 14.99) == math.inf
    result = stand_damper.without_damper(load_design(), 4)
    with pytest.raises(ValueError, match="definition"):
        settling.settling_time(result, "fastest")
    with pytest.raises(ValueError, match="band"):
        settling.settling_time(result, "envelope", band=0.0)
    with pytest.raises(ValueError, match="measure_step_s"):
        settling.settling_time(result, "measured", measure_step_s=0.5)
    with pytest.raises(ValueError, match="key"):
        settling.participating_mode(result.release_table, "frequency_hz")
    with pytest.raises(ValueError, match="x\\(0\\)"):
        settling.release_modes(np.eye(1), np.eye(1), np.eye(1), np.array([1.0]), np.array([0.0]))


#: Private names of other modules still used, until dynamics.evaluation makes them public
#: (reported: evaluation.force_vector and Result.static_coordinates).
PENDING_PRIVATE: set[str] = set()


def test_library_layers_know_nothing_of_the_thesis_or_the_book():
    """The damper package and dynamics.settling never import the thesis or book layers, never
    read data (issue 8: the library is usable without the thesis) and use no private name of
    another module beyond the two pending ones."""
    import re

    root = Path(__file__).resolve().parents[1] / "src" / "microscope_support"
    files = sorted((root / "damper").glob("*.py")) + [root / "dynamics" / "settling.py"]
    for path in files:
        text = path.read_text()
        imports = "\n".join(re.findall(r"^\s*(?:from|import) .+$", text, re.M))
        for forbidden in ("microscope_support.thesis", "microscope_support.book", "data_files"):
            assert forbidden not in imports, f"{path.name} imports {forbidden}"
        assert "data/thesis" not in text and "read_table" not in text, f"{path.name} reads data"
        imported = {
            name.strip().split(" as ")[0]
            for names in re.findall(r"^from \S+ import (.+)$", text, re.M)
            for name in names.strip("()").split(",")
        }
        private = {n for n in imported if n.startswith("_") and n != "__future__"}
        attributes = set(re.findall(r"\b(?:result|self)\.(_[a-z]\w*)", text)) if path.name == "settling.py" else set()
        assert private | attributes <= PENDING_PRIVATE, f"{path.name} uses private {private | attributes}"
