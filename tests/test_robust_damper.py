"""Tests of microscope_support.damper.robust: the worst-case TMD tuning (beyond the thesis).

The robust designs are re-evaluated through the public model (damper.evaluate_with_damper)
and compared with the thesis's practical damper (Table 5.3, read from data/); tolerances
are stated in each test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from microscope_support import load_design
from microscope_support.damper import stand_damper as dm
from microscope_support.damper import robust as rd
from microscope_support.thesis import ch5

DESIGN = load_design()
MASSES = (9.0, 10.0, 12.0)


@pytest.fixture(scope="module")
def m1():
    return dm.stand_equivalent_sdof(DESIGN, 4)[0].mass_kg


@pytest.fixture(scope="module")
def robust(m1):
    return {mu: rd.robust_damper(mu, DESIGN, m1_kg=m1) for mu in (0.10, 0.05, 0.01)}


@pytest.fixture(scope="module")
def practical():
    return ch5.practical_damper()


@pytest.fixture(scope="module")
def practical_cases(practical):
    return rd.case_table(practical, DESIGN, microscope_masses_kg=MASSES)


def test_robust_design_uses_the_model_mass_ratio(robust, m1):
    """m2 = mu m1 with m1 the model's effective mass (eq. 5.1.6 on the model), 1e-12."""
    for mu, design in robust.items():
        assert design.damper.mass_kg == pytest.approx(mu * m1, rel=1e-12)
        assert len(design.cases) == 18 and design.worst_case_s == max(design.case_settling_times_s)


def test_robust_design_re_evaluated_is_not_worse_than_practical(robust, practical, practical_cases):
    """The mu = 0.10 robust damper (m2 = 3.04 kg, lighter than Table 5.3's 3.22 kg), re-evaluated
    case by case with evaluate_with_damper: its worst envelope time equals the optimiser's
    (1e-9 relative, an independent path through DamperResult), and its worst case is below
    the practical damper's, both by the envelope time and by the time measured on the
    simulated response."""
    design = robust[0.10]
    table = rd.case_table(design.damper, DESIGN, microscope_masses_kg=MASSES)
    assert table["settling_envelope_s"].max() == pytest.approx(design.worst_case_s, rel=1e-9)
    np.testing.assert_allclose(table["settling_envelope_s"], design.case_settling_times_s, rtol=1e-9)
    assert design.damper.mass_kg < practical.mass_kg
    assert table["settling_envelope_s"].max() < practical_cases["settling_envelope_s"].max()
    assert table["settling_measured_s"].max() < practical_cases["settling_measured_s"].max()
    # measured never exceeds the envelope (+0.01 s for the 10 ms release ramp)
    assert (table["settling_measured_s"] <= table["settling_envelope_s"] + 0.01).all()


def test_robust_design_beats_the_practical_tuning_at_equal_mass(robust, practical):
    """At the same mass (m2 = 0.10 m1) the practical tuning f2 = 2.80 Hz, zeta2 = 0.29 has a
    worst case at least 10 % longer than the robust one."""
    design = robust[0.10]
    cases = rd.robust_cases(DESIGN, design.damper.mass_kg, microscope_masses_kg=MASSES)
    worst_practical = rd.worst_case_settling_time(cases, practical.frequency_hz, practical.damping_ratio)
    assert design.worst_case_s < worst_practical / 1.10


def test_robust_design_is_a_local_minimum(robust):
    """No tuning within +-3 % of f2 and +-10 % of zeta2 (7 x 7 points) improves the worst case
    by more than 1e-3 s."""
    for mu in (0.10, 0.01):
        design = robust[mu]
        cases = rd.robust_cases(DESIGN, design.damper.mass_kg, microscope_masses_kg=MASSES)
        f0, z0 = design.damper.frequency_hz, design.damper.damping_ratio
        best = min(
            rd.worst_case_settling_time(cases, f0 * (1 + a), z0 * (1 + b))
            for a in np.linspace(-0.03, 0.03, 7)
            for b in np.linspace(-0.1, 0.1, 7)
        )
        assert best >= design.worst_case_s - 1e-3


def test_differential_evolution_agrees_with_the_grid_search(robust):
    """Seeded differential evolution finds the same optimum for mu = 0.05: worst case within
    1 % and f2 within 2 %; re-running with the same seed gives identical numbers."""
    grid = robust[0.05]
    cases = rd.robust_cases(DESIGN, grid.damper.mass_kg, microscope_masses_kg=MASSES)
    de = rd.robust_damper(
        0.05,
        DESIGN,
        m1_kg=grid.structure_mass_kg,
        method="differential-evolution",
        max_evaluations=320,
        seed=3,
        cases=cases,
    )
    again = rd.robust_damper(
        0.05,
        DESIGN,
        m1_kg=grid.structure_mass_kg,
        method="differential-evolution",
        max_evaluations=320,
        seed=3,
        cases=cases,
    )
    assert de.worst_case_s == pytest.approx(grid.worst_case_s, rel=0.01)
    assert de.damper.frequency_hz == pytest.approx(grid.damper.frequency_hz, rel=0.02)
    assert (again.damper.frequency_hz, again.damper.damping_ratio) == (de.damper.frequency_hz, de.damper.damping_ratio)


def test_heavier_damper_settles_faster_in_the_worst_case(robust):
    """The worst-case settling time decreases with the mass ratio (0.01 > 0.05 > 0.10), and
    every robust damper beats the bare stand's worst case."""
    bare = rd.case_table(None, DESIGN, microscope_masses_kg=MASSES)["settling_envelope_s"].max()
    assert robust[0.01].worst_case_s > robust[0.05].worst_case_s > robust[0.10].worst_case_s
    assert robust[0.01].worst_case_s < bare


def test_sensitivity_map(practical, robust):
    """The map's nominal point is the worst case of the nominal damper (1e-12); a damper that
    has lost 75 % of its damping is worse than the nominal one (practical and robust), and the
    robust damper detuned by +-15 % is worse than tuned. (The practical damper is not at the
    worst-case optimum: lowering its f2 by 15 % improves its worst case, 2.55 vs 2.65 s.)"""
    for damper in (practical, robust[0.10].damper):
        cases = rd.robust_cases(DESIGN, damper.mass_kg, microscope_masses_kg=MASSES)
        table = rd.sensitivity_map(damper, [-15.0, 0.0, 15.0], [0.25, 1.0], cases=cases)
        nominal = rd.worst_case_settling_time(cases, damper.frequency_hz, damper.damping_ratio)
        assert table.loc[1.0, 0.0] == pytest.approx(nominal, rel=1e-12)
        assert table.loc[0.25, 0.0] > nominal
    assert table.loc[1.0, -15.0] > nominal and table.loc[1.0, 15.0] > nominal


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"mu": 0.0}, "mu"),
        ({"mu": -0.1}, "mu"),
        ({"mu": math.nan}, "mu"),
        ({"mu": 1.5}, "mu"),
        ({"method": "random"}, "method"),
        ({"f2_bounds_hz": (3.0, 2.0)}, "f2_bounds_hz"),
        ({"zeta2_bounds": (0.0, 0.5)}, "zeta2_bounds"),
        ({"configurations": [7]}, "configurations"),
        ({"configurations": []}, "configurations"),
        ({"microscope_masses_kg": [-9.0]}, "microscope_masses_kg"),
        ({"grid_size": (1, 5)}, "grid_size"),
        ({"directions": "up"}, "directions"),
    ],
)
def test_bad_input_raises_value_error_naming_the_parameter(kwargs, name):
    args = {"mu": 0.1, "m1_kg": 30.0, **kwargs}
    with pytest.raises(ValueError, match=name):
        rd.robust_damper(args.pop("mu"), DESIGN, **args)


def test_bad_sensitivity_input(practical):
    with pytest.raises(ValueError, match="zeta2_factors"):
        rd.sensitivity_map(practical, [0.0], [-0.5], configurations=[4], microscope_masses_kg=[10.0])
    with pytest.raises(ValueError, match="f2_shifts_pct"):
        rd.sensitivity_map(practical, [-150.0], [1.0], configurations=[4], microscope_masses_kg=[10.0])
    with pytest.raises(ValueError, match="m2_kg"):
        rd.robust_cases(DESIGN, 0.0)


def test_case_grid_evaluation_is_chunkable(robust):
    """evaluate_case_grid, a pure function of plain inputs, gives the same settling times for
    the whole grid of cases as for chunks of it concatenated (bit for bit), and the same as the
    optimiser's own per-case times for the robust tuning (1e-12)."""
    design = robust[0.10]
    grid = rd.case_grid(microscope_masses_kg=MASSES)
    assert grid == design.cases
    tunings = [(design.damper.frequency_hz, design.damper.damping_ratio), (2.8, 0.29)]
    whole = rd.evaluate_case_grid(DESIGN, design.damper.mass_kg, tunings, grid)
    chunks = [
        rd.evaluate_case_grid(DESIGN, design.damper.mass_kg, tunings, grid[i : i + 7]) for i in range(0, len(grid), 7)
    ]
    assert whole.shape == (2, 18)
    np.testing.assert_array_equal(np.hstack(chunks), whole)
    np.testing.assert_allclose(whole[0], design.case_settling_times_s, rtol=1e-12)
    with pytest.raises(ValueError, match="configuration"):
        rd.evaluate_case_grid(DESIGN, 3.0, tunings, [(7, 10.0)])


def test_same_inputs_give_the_same_tradeoff_table(robust, m1):
    """No timing in the results: the trade-off table of a re-run is identical (same inputs,
    same book), and it has no column of seconds of computing."""
    again = rd.robust_damper(0.05, DESIGN, m1_kg=m1)
    first = rd.tradeoff_table({0.05: robust[0.05]})
    assert first.equals(rd.tradeoff_table({0.05: again}))
    assert "seconds" not in first.columns and not hasattr(again, "seconds")


def test_stacked_evaluation_is_the_pair_by_pair_one_bit_for_bit():
    """tuning_settling_times evaluates blocks of (tuning, case) pairs as one stacked
    eigenvalue problem: every settling time is exactly the one RobustCase.settling_time gives
    for that pair alone (the optimiser's path depends on it), also for cases of different
    sizes (a horizontal and a 3-D damper) and across the blocks of the stack."""
    from microscope_support.dynamics import settling

    cases = rd.robust_cases(DESIGN, 3.0, configurations=(1, 4), microscope_masses_kg=(9.0, 12.0))
    tunings = [(1.9 + 0.037 * i, 0.02 + 0.011 * i) for i in range(300)]  # more pairs than one block
    stacked = rd.tuning_settling_times(cases, tunings)
    assert stacked.shape == (300, 4)
    single = np.array([[case.settling_time(f2, zeta2) for case in cases] for f2, zeta2 in tunings[::29]])
    np.testing.assert_array_equal(stacked[::29], single)
    mixed = [
        cases[0],
        rd.robust_cases(DESIGN, 3.0, configurations=(4,), microscope_masses_kg=(10.0,), directions="3d")[0],
    ]
    np.testing.assert_array_equal(
        rd.tuning_settling_times(mixed, tunings[:3]),
        [[case.settling_time(f2, zeta2) for case in mixed] for f2, zeta2 in tunings[:3]],
    )
    assert rd.tuning_settling_times(cases, []).shape == (0, 4)
    states = np.stack([case.state_matrix(2.8, 0.29) for case in cases])
    modes = settling.release_modes_of_state_matrices(
        states, np.stack([c.static_state for c in cases]), np.stack([c.output_row for c in cases])
    )
    for case, got in zip(cases, modes):
        alone = case.release_modes(2.8, 0.29)
        np.testing.assert_array_equal(got.eigenvalues, alone.eigenvalues)
        np.testing.assert_array_equal(got.amplitudes, alone.amplitudes)
        assert got.initial_displacement_m == alone.initial_displacement_m
    with pytest.raises(settling.SettlingError, match="stack of square"):
        settling.release_modes_of_state_matrices(states[0], cases[0].static_state, cases[0].output_row)
