"""Tests of microscope_support.damper.stand_damper (the stand with a tuned mass damper) and of
microscope_support.thesis.ch5 (its thesis chapter 5 tables).

Thesis values are read from data/ (data_files); every tolerance is stated where it is used.
The two-mass theory itself is tested in test_tmd.py; here: the equivalent SDOF from the
model, the extended multibody model (matrices, limits, Table 5.4, the mean settling
times), the settling-time definitions, the receptance and bad input.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm

from microscope_support import evaluate, load_design
from microscope_support.dynamics import analysis
from microscope_support import data_files
from microscope_support.damper import derivation as damper_derivation
from microscope_support.damper import stand_damper as dm
from microscope_support.damper import two_mass as tmd
from microscope_support.damper.parameters import DIRECTIONS, TunedMassDamper
from microscope_support.dynamics import metrics, settling
from microscope_support.model.matrices import POINTS, stand_matrices
from microscope_support.thesis import ch5
from microscope_support.thesis.comparison import thesis_mean_settling_time

DESIGN = load_design()
MIC = POINTS.index("Microscope")
YOKE = POINTS.index("CoM Yoke")


@pytest.fixture(scope="module")
def table_5_4():
    return data_files.read_table("table_5_4_tmd_performance").set_index("configuration")


@pytest.fixture(scope="module")
def practical():
    return ch5.practical_damper()


@pytest.fixture(scope="module")
def practical_table(practical):
    return dm.performance_table(DESIGN, practical).set_index("configuration")


@pytest.fixture(scope="module")
def bare_table():
    return dm.performance_table(DESIGN, None).set_index("configuration")


def _random_designs(n: int, seed: int):
    """Designs with every study variable drawn in its chapter 4 study range and random angles."""
    from microscope_support.design import variable_table

    rng = np.random.default_rng(seed)
    table = variable_table()
    out = []
    for _ in range(n):
        values = {}
        for name, row in table.iterrows():
            if row["study_mode"] in ("relative", "absolute"):
                values[name] = rng.uniform(float(row["study_min"]), float(row["study_max"]))
        for name in ("axis1", "axis2", "axis3", "axis4", "axis5", "axis6"):
            values[name] = rng.uniform(float(table.loc[name, "practical_min"]), float(table.loc[name, "practical_max"]))
        for body in "1234":
            names = [f"{body}-Ixx", f"{body}-Iyy", f"{body}-Izz"]
            small = sorted(values[k] for k in names)
            largest = max(names, key=values.get)
            values[largest] = min(values[largest], small[0] + small[1])
        out.append(DESIGN.with_values(values))
    return out


# ------------------------------------------------------------ equivalent SDOF (5.1.1)
def test_thesis_equivalent_sdof_reproduces_table_5_1():
    """From Table 3.2 and Table 2.2: m1 to 0.05 kg, k1 to 1 N/m (printed 10639 vs 10638.3),
    f1 to 0.005 Hz (Table 5.1 prints 32.2 kg, 10639 N/m, 2.89 Hz)."""
    table = data_files.read_table("table_5_1_sdof").set_index("quantity")["value"].astype(float)
    sdof = ch5.thesis_equivalent_sdof()
    assert sdof.mass_kg == pytest.approx(table["m1"], abs=0.05)
    assert sdof.stiffness_n_per_m == pytest.approx(table["k1"], abs=1.0)
    assert sdof.natural_frequency_hz == pytest.approx(table["omega1"], abs=0.005)
    assert sdof.damping_ratio == pytest.approx(table["zeta1"], abs=1e-12)


def test_model_equivalent_sdof_against_table_5_1_and_the_model():
    """The same from the model's own static CoM deflections (literal reading). The model's
    deflections differ from Table 3.2's (Microscope 1.152 vs 1.22 mm), so m1 is within 8 %,
    k1 within 1 % and f1 within 4 % of Table 5.1; f1 is within 4 % of the model's own first
    natural frequency (the SDOF's purpose). The Yoke term is M4 exactly (y_j = y_L)."""
    table = data_files.read_table("table_5_1_sdof").set_index("quantity")["value"].astype(float)
    sdof, bodies = dm.stand_equivalent_sdof(DESIGN, 4)
    assert sdof.mass_kg == pytest.approx(table["m1"], rel=0.08)
    assert sdof.stiffness_n_per_m == pytest.approx(table["k1"], rel=0.01)
    assert sdof.natural_frequency_hz == pytest.approx(table["omega1"], rel=0.04)
    first = evaluate(DESIGN, 4).first_frequency_hz
    assert sdof.natural_frequency_hz == pytest.approx(first, rel=0.04)
    yoke = bodies.set_index("body").loc["Yoke"]
    assert yoke["effective_mass_kg"] == pytest.approx(DESIGN["M4"], rel=1e-12)
    assert bodies["effective_mass_kg"].sum() == pytest.approx(sdof.mass_kg, rel=1e-12)
    # independent: k_eq from the compliance of the Yoke CoM to the force at the microscope
    m = stand_matrices(DESIGN, 4)
    compliance = m.point_jacobians[YOKE][2] @ (m.microscope_jacobian[2] / np.diag(m.stiffness))
    assert sdof.stiffness_n_per_m == pytest.approx(1 / abs(compliance), rel=1e-10)


def test_optimal_damper_table_reproduces_table_5_2():
    """Abubakar-Farid (eq. 5.1.11, eq. 5.1.12 with the term outside the root) on the thesis's
    SDOF: q to 0.0006, m2 to 0.005 kg, f2 to 0.01 Hz, zeta2 to 0.0006. k2 = m2 (2 pi f2)^2
    from the unrounded q is up to 0.6 % above the printed k2 (857 vs 853 N/m: erratum; the
    printed k2 follows from the rounded f2)."""
    thesis = data_files.read_table("table_5_2_optimal_tmd").set_index("mu")
    ours = dm.optimal_damper_table(ch5.thesis_equivalent_sdof(), tuple(thesis.index)).set_index("mu")
    for mu, row in thesis.iterrows():
        assert ours.loc[mu, "q_opt"] == pytest.approx(row["q_opt"], abs=6e-4)
        assert ours.loc[mu, "m2_kg"] == pytest.approx(row["m2_kg"], abs=5e-3)
        assert ours.loc[mu, "f2_hz"] == pytest.approx(row["omega2_hz"], abs=0.01)
        assert ours.loc[mu, "zeta2_opt"] == pytest.approx(row["zeta2_opt"], abs=6e-4)
        assert ours.loc[mu, "k2_n_per_m"] == pytest.approx(row["k2_n_per_m"], rel=0.006)
        printed_k2 = row["m2_kg"] * (2 * math.pi * row["omega2_hz"]) ** 2
        assert printed_k2 == pytest.approx(row["k2_n_per_m"], abs=1.0)  # printed to 1 N/m
        # eq. 5.1.12 as printed does not give the table
        assert abs(ours.loc[mu, "zeta2_eq_5_1_12_as_printed"] - row["zeta2_opt"]) > 0.005


def test_small_damper_in_the_model_matches_two_mass_theory():
    """A single-direction damper along the force in configuration 4 against the two-mass
    system (tmd.eigenvalues) built from the first mode's effective mass at the Yoke CoM
    (damper.modal_equivalent_sdof): the two modes near f1 agree within 0.2 % in frequency
    and 0.002 in damping ratio for mu = 0.002-0.05 (the other modes are >= 4.4 Hz away)."""
    sdof = dm.modal_equivalent_sdof(DESIGN, 4)
    for mu in (0.002, 0.01, 0.05):
        f2, zeta2 = 0.95 * sdof.natural_frequency_hz, 0.1
        r = dm.evaluate_with_damper(DESIGN, 4, mu * sdof.mass_kg, f2, zeta2, "force")
        lam = r.eigenvalues[r.eigenvalues.imag > 0]
        lam = lam[np.argsort(np.abs(lam))][:2]
        two = tmd.eigenvalues(f2 / sdof.natural_frequency_hz, zeta2, mu, sdof.damping_ratio)
        two = two[two.imag > 0] * sdof.natural_angular_frequency_rad_s
        two = two[np.argsort(np.abs(two))]
        np.testing.assert_allclose(np.abs(lam), np.abs(two), rtol=2e-3)
        np.testing.assert_allclose(-lam.real / np.abs(lam), -two.real / np.abs(two), atol=2e-3)


# ------------------------------------------------------------ extended model: matrices
def test_extended_matrices_symmetric_and_definite_for_random_designs():
    """M_ext symmetric positive definite, K_ext and C_ext symmetric positive semi-definite,
    for 12 random designs (chapter 4 study ranges, random angles) and random dampers."""
    rng = np.random.default_rng(11)
    for design in _random_designs(12, seed=5):
        damper = TunedMassDamper(
            rng.uniform(0.05, 10), rng.uniform(0.5, 10), rng.uniform(0, 0.8), rng.choice(list(DIRECTIONS))
        )
        m = dm.damper_matrices(design, None, damper)
        n = 12 + damper.n_directions
        assert m.mass.shape == m.stiffness.shape == m.damping.shape == (n, n)
        for matrix in (m.mass, m.stiffness, m.damping):
            np.testing.assert_allclose(matrix, matrix.T, rtol=0, atol=1e-12 * np.abs(matrix).max())
        assert np.linalg.eigvalsh(m.mass).min() > 0
        assert np.linalg.eigvalsh(m.stiffness).min() > 0
        assert np.linalg.eigvalsh(m.damping).min() >= 0


def test_extended_mass_matrix_equals_numeric_assembly():
    """The sympy-derived M_ext equals M + m2 J^T J, m2 J^T E, m2 E^T E assembled from the
    stand's generated Yoke-CoM Jacobian and the Yoke frame (the joint C spring axes, which
    are the Yoke frame's axes), to 1e-12 relative."""
    for design in _random_designs(4, seed=8):
        stand = stand_matrices(design, None)
        yoke_frame = stand.spring_axes()[:, 9:12]
        jac = stand.point_jacobians[YOKE]
        for directions, columns in (("horizontal", [0, 2]), ("3d", [0, 1, 2])):
            m2 = 2.5
            e = yoke_frame[:, columns]
            expected = np.block([[stand.mass + m2 * jac.T @ jac, m2 * jac.T @ e], [m2 * e.T @ jac, m2 * e.T @ e]])
            got = dm.damper_matrices(design, None, TunedMassDamper(m2, 3.0, 0.2, directions)).mass
            np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12 * np.abs(expected).max())
        force = dm.damper_matrices(design, None, TunedMassDamper(1.0, 3.0, 0.2, "force"))
        np.testing.assert_allclose(force.damper_directions[:, 0], [0, 0, -1.0], atol=1e-12)  # along Fz


def test_generated_source_matches_sympy_and_is_cached(tmp_path, monkeypatch):
    """The cached function equals sympy's own evaluation of M_ext (1e-12 relative), is
    written once and reused (not re-derived) on the next load."""
    import sympy as sp

    monkeypatch.setenv("MICROSCOPE_SUPPORT_CACHE", str(tmp_path))
    dm.generated_damper_functions.cache_clear()
    try:
        functions = dm.generated_damper_functions(1)
        files = list(tmp_path.glob("damper1_*.py"))
        assert len(files) == 1
        stamp = files[0].stat().st_mtime_ns
        dm.generated_damper_functions.cache_clear()
        dm.generated_damper_functions(1)
        assert files[0].stat().st_mtime_ns == stamp
        mass, args = damper_derivation.derive_extended_mass_matrix(1)
        rng = np.random.default_rng(2)
        values = rng.uniform(0.2, 1.5, len(args))
        # xreplace with 30-digit floats evaluates the expressions exactly enough (and fast)
        exact = np.array(mass.xreplace({a: sp.Float(v, 30) for a, v in zip(args, values)}).evalf(), dtype=float)
        np.testing.assert_allclose(functions["extended_mass_matrix"](*values), exact, rtol=1e-12)
        assert isinstance(mass, sp.MatrixBase) and mass.shape == (13, 13)
    finally:
        dm.generated_damper_functions.cache_clear()


# ---------------------------------------------------------------- extended model: limits
@pytest.mark.parametrize("directions", list(DIRECTIONS))
def test_vanishing_damper_mass_reproduces_the_stand(directions):
    """m2 = 1e-7 kg: the stand's 12 frequencies to 1e-6 relative plus d modes at f2 (1e-6);
    the static deflection is exactly the stand's (the damper carries no static load)."""
    for c in (1, 4, 6):
        bare = evaluate(DESIGN, c)
        r = dm.evaluate_with_damper(DESIGN, c, 1e-7, 2.2, 0.29, directions)
        f = np.sort(r.frequencies_hz)
        nd = TunedMassDamper(1, 1, 0, directions).n_directions
        damper_modes = np.abs(f - 2.2) < 1e-4
        assert damper_modes.sum() == nd
        np.testing.assert_allclose(f[damper_modes], 2.2, rtol=1e-6)
        np.testing.assert_allclose(f[~damper_modes], bare.frequencies_hz, rtol=1e-6)
        assert r.static_deflection_mm == pytest.approx(bare.static_deflection_mm, rel=1e-12)
        np.testing.assert_allclose(
            r.static_deflections_mm.to_numpy(), bare.static_deflections_mm.to_numpy(), rtol=1e-12, atol=1e-15
        )


def test_zero_damper_mass_is_the_bare_stand():
    """m2 = 0 is allowed and means no damper: identical to evaluate()."""
    bare = evaluate(DESIGN, 4)
    r = dm.evaluate_with_damper(DESIGN, 4, 0.0, 2.8, 0.29)
    np.testing.assert_array_equal(r.frequencies_hz, bare.frequencies_hz)
    assert r.settling_time_s == bare.settling_time_s
    assert not r.has_damper


@pytest.mark.parametrize("directions", list(DIRECTIONS))
def test_rigid_damper_is_an_added_yoke_mass(directions):
    """A very stiff damper (f2 = 3000 Hz) is a point mass rigidly at the Yoke's CoM: the
    stand with M4 + m2 (CoM and inertia unchanged, since the point is the CoM). The lowest
    12 frequencies agree to 2e-5 relative and the damping ratios to 2e-5 absolute."""
    m2 = 3.22
    for c in (1, 4):
        stiff = dm.evaluate_with_damper(DESIGN, c, m2, 3000.0, 0.05, directions)
        heavier = evaluate(DESIGN.with_values(M4=DESIGN["M4"] + m2), c)
        np.testing.assert_allclose(stiff.frequencies_hz[:12], heavier.frequencies_hz, rtol=2e-5)
        np.testing.assert_allclose(stiff.damping_ratios[:12], heavier.damping_ratios, atol=2e-5)
        assert stiff.frequencies_hz[12] > 1000


def test_free_response_conserves_energy_without_damping():
    """With all damping removed the extended model's energy is conserved over a free motion
    (matrix exponential, 1e-9 relative): M_ext and K_ext are a consistent pair."""
    m = dm.damper_matrices(DESIGN, 1, TunedMassDamper(3.22, 2.8, 0.0, "3d"))
    n = m.mass.shape[0]
    a = analysis.state_matrix(m.mass, np.zeros((n, n)), m.stiffness)
    x0 = np.random.default_rng(4).normal(size=2 * n) * np.r_[np.full(12, 1e-4), np.full(3, 1e-3), np.full(n, 1e-3)]

    def energy(x):
        q, v = x[:n], x[n:]
        return 0.5 * v @ m.mass @ v + 0.5 * q @ m.stiffness @ q

    for t in (0.1, 0.73, 2.0):
        assert energy(expm(a * t) @ x0) == pytest.approx(energy(x0), rel=1e-9)


# ------------------------------------------------------------------------ Table 5.4
def test_practical_damper_reproduces_table_5_4(table_5_4, practical_table):
    """Table 5.3's damper, horizontal, in the six configurations: first natural frequency
    within 0.05 Hz and its damping ratio within 1.5 percentage points of Table 5.4 (the
    bare model itself differs from Table 4.12 by up to 0.06 Hz and 0.9 points)."""
    for c, row in table_5_4.iterrows():
        assert practical_table.loc[c, "first_frequency_hz"] == pytest.approx(row["first_frequency_hz"], abs=0.05)
        assert practical_table.loc[c, "damping_ratio_pct"] == pytest.approx(row["damping_ratio_pct"], abs=1.5)


def test_mean_settling_times_and_reduction(table_5_4, practical_table, bare_table):
    """Mean of eq. 1.4.1 (first mode) over the six configurations: the practical damper
    within 5 % of 1.45 s, its reduction within 3 points of -77.4 %, the optimal dampers of
    Table 5.2 with mu = 0.05 and 0.01 within 5 % of 2.26 s and 3.87 s. The thesis's 1.45 s
    itself is the mean of eq. 1.4.1 over Table 5.4 (to 0.005 s)."""
    assert thesis_mean_settling_time(table_5_4.reset_index()) == pytest.approx(
        data_files.scalar("tmd_practical_settling_time_s"), abs=0.005
    )
    mean = practical_table["settling_first_mode_s"].mean()
    assert mean == pytest.approx(data_files.scalar("tmd_practical_settling_time_s"), rel=0.05)
    reduction = metrics.relative_change_pct(mean, bare_table["settling_first_mode_s"].mean())
    assert reduction == pytest.approx(data_files.scalar("tmd_practical_settling_time_change_pct"), abs=3.0)
    for mu, key in ((0.05, "tmd_optimal_mu005_settling_time_s"), (0.01, "tmd_optimal_mu001_settling_time_s")):
        table = dm.performance_table(DESIGN, ch5.table_5_2_damper(mu), definitions=("first_mode",))
        assert table["settling_first_mode_s"].mean() == pytest.approx(data_files.scalar(key), rel=0.05)


def test_microscope_module_range_reproduces_section_5_2():
    """Sections 4.3 and 5.2: Mmic 9-12 kg; the highest first frequency is configuration 2 with
    9 kg (3.69 Hz), the lowest configuration 6 with 12 kg (2.67 Hz). The model finds the same
    cases as the extremes, within 0.02 Hz and 0.06 Hz (literal reading)."""
    table = dm.microscope_mass_frequency_table(DESIGN, microscope_masses_kg=(9.0, 10.0, 11.0, 12.0))
    stacked = table.stack()
    assert stacked.idxmax() == (2, 9.0)
    assert stacked.idxmin() == (6, 12.0)
    assert stacked.max() == pytest.approx(data_files.scalar("tmd_highest_frequency_hz"), abs=0.02)
    assert stacked.min() == pytest.approx(data_files.scalar("tmd_lowest_frequency_hz"), abs=0.06)


# ---------------------------------------------------------------- settling time checks
def _slowest_period_s(result) -> float:
    table = result.release_table
    row = table[table["participating"] & (table["damping_ratio"] < 1)].sort_values("decay_rate_per_s").iloc[0]
    return 1 / (row["frequency_hz"] * math.sqrt(1 - row["damping_ratio"] ** 2))


@pytest.mark.parametrize("c", [1, 2, 3, 4, 5, 6])
def test_envelope_settling_time_brackets_the_measured_one(c, practical):
    """The envelope bounds the response, so the time measured on the simulated response of
    eq. 2.1.1 lies between the envelope time minus half a damped period of the slowest
    participating mode (the last peak can fall inside the band up to half a period before
    the envelope does) and the envelope time plus 0.01 s (the 10 ms release ramp and the
    2 ms output step): with and without the damper."""
    for r in (
        dm.without_damper(DESIGN, c),
        dm.evaluate_with_damper(DESIGN, c, practical.mass_kg, practical.frequency_hz, practical.damping_ratio),
    ):
        envelope, measured = r.settling_time("envelope"), r.settling_time("measured")
        assert envelope - 0.5 * _slowest_period_s(r) - 0.01 <= measured <= envelope + 0.01


def test_eq_1_4_1_against_measured_settling_time(bare_table, practical_table):
    """Without a damper one mode dominates and eq. 1.4.1 on the first mode is an upper
    estimate of the measured time: within [-0.5 T_d - 0.01 s, +8 %] (it assumes the whole
    release amplitude in that mode; the model gives it 87-97 %, see release_table). With
    the damper, the first mode is not the slowest in configurations 1 and 2: eq. 1.4.1 on it
    is more than 25 % below the measured time there, which is why the envelope is used."""
    for _c, row in bare_table.iterrows():
        assert row["settling_measured_s"] <= row["settling_first_mode_s"] + 0.01
        assert row["settling_measured_s"] >= row["settling_first_mode_s"] / 1.08 - 0.2
    for c in (1, 2):
        row = practical_table.loc[c]
        assert row["settling_first_mode_s"] < 0.75 * row["settling_measured_s"]


def test_envelope_equals_eq_1_4_1_for_a_single_mode():
    """For one underdamped mode with x(0) = x0, x'(0) = 0 the envelope time is eq. 1.4.1 (1e-6 s)."""
    for zeta, f in ((0.026, 2.89), (0.2, 3.5), (0.6, 1.0)):
        w = 2 * math.pi * f
        mass, damping, stiffness = np.eye(1), np.array([[2 * zeta * w]]), np.array([[w**2]])
        modes = settling.release_modes(mass, damping, stiffness, np.array([1e-3]), np.array([1.0]))
        assert settling.envelope_settling_time(modes) == pytest.approx(metrics.settling_time(w, zeta), abs=1e-6)
        assert modes.relative_amplitudes[0] == pytest.approx(1 / math.sqrt(1 - zeta**2), rel=1e-10)


def test_release_modes_reproduce_the_free_response():
    """sum_j Re(c_j exp(lambda_j t)) equals analysis.free_response from the static state (1e-9)."""
    r = dm.evaluate_with_damper(DESIGN, 1)
    t = np.linspace(0, 3, 301)
    m = r.matrices
    out = r.force_direction @ m.microscope_jacobian
    free = analysis.free_response(
        m.mass, m.damping, m.stiffness, r.static_coordinates, np.zeros_like(r.static_coordinates), out[None, :], t
    ).displacement[0]
    np.testing.assert_allclose(r.release_modes.displacement(t), free, rtol=0, atol=1e-9 * abs(free[0]))
    assert np.all(r.release_modes.envelope(t) >= np.abs(free) / abs(free[0]) - 1e-12)


# ------------------------------------------------------------------- other analyses
def test_receptance_against_state_space_and_static_compliance(practical):
    """|X/F| of the microscope equals |c (i w - A)^-1 b| of the first-order form (1e-9
    relative); at 0 Hz it is the static compliance, the same with and without the damper;
    the damper lowers the resonance peak of configuration 4 by more than half."""
    f = np.linspace(0.0, 8.0, 801)
    bare = evaluate(DESIGN, 4)
    tuned = dm.evaluate_with_damper(DESIGN, 4, practical.mass_kg, practical.frequency_hz, practical.damping_ratio)
    for r in (bare, tuned):
        h = dm.frequency_response_mm_per_n(r, f)
        m = r.matrices
        n = m.mass.shape[0]
        a = analysis.state_matrix(m.mass, m.damping, m.stiffness)
        row = r.force_direction @ m.microscope_jacobian
        b = np.concatenate([np.zeros(n), np.linalg.solve(m.mass, row)])
        c = np.concatenate([row, np.zeros(n)])
        for k in (0, 300, 377, 650):
            expected = abs(c @ np.linalg.solve(2j * np.pi * f[k] * np.eye(2 * n) - a, b)) * 1e3
            assert h[k] == pytest.approx(expected, rel=1e-9)
        assert h[0] == pytest.approx(abs(r.static_deflection_mm) / np.linalg.norm(r.force_n), rel=1e-10)
    peak_bare = dm.frequency_response_mm_per_n(bare, f).max()
    peak_tuned = dm.frequency_response_mm_per_n(tuned, f).max()
    assert peak_tuned < 0.5 * peak_bare


def test_section_5_2_six_percent_claim_does_not_hold():
    """f2 = 2.80 Hz, zeta2 = 0.29, mu = 0.10 over 2.67-3.69 Hz (scalar_results): the minimum
    added damping is below the claimed 6 % for both definitions, with zeta1 = 0 (the diagram)
    and with the model's zeta1, and it occurs at the lowest frequency, 2.67 Hz. The value
    agrees with tmd.added_damping evaluated there directly (1e-12)."""
    low, high = data_files.scalar("tmd_lowest_frequency_hz"), data_files.scalar("tmd_highest_frequency_hz")
    practical = data_files.read_table("table_5_3_practical_tmd").iloc[0]
    zeta1_model = evaluate(DESIGN, 4).first_damping_ratio
    claim = data_files.scalar("tmd_bierum_min_added_damping_pct") / 100
    table = tmd.added_damping_over_range(
        practical["omega2_hz"],
        practical["zeta2"],
        (low, high),
        data_files.scalar("tmd_bierum_diagram_mu"),
        (0.0, zeta1_model),
    )
    assert not table["holds"].any()
    assert (table["min_added_damping"] < claim).all()
    assert table["f1_at_min_hz"].to_numpy() == pytest.approx(low, abs=1e-9)
    assert (table["f1_covered_low_hz"] > low).all()
    for _, row in table.iterrows():
        direct = tmd.added_damping(
            practical["omega2_hz"] / low, practical["zeta2"], 0.1, row["zeta1"], row["definition"]
        )
        assert row["min_added_damping"] == pytest.approx(float(direct), abs=1e-12)


# ------------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"m2_kg": -1.0}, "m2_kg"),
        ({"m2_kg": math.nan}, "m2_kg"),
        ({"m2_kg": math.inf}, "m2_kg"),
        ({"m2_kg": "heavy"}, "m2_kg"),
        ({"f2_hz": 0.0}, "f2_hz"),
        ({"f2_hz": -2.8}, "f2_hz"),
        ({"f2_hz": math.inf}, "f2_hz"),
        ({"zeta2": -0.1}, "zeta2"),
        ({"zeta2": math.nan}, "zeta2"),
        ({"directions": "vertical"}, "directions"),
        ({"directions": 2}, "directions"),
        ({"measure_step_s": 0.0}, "measure_step_s"),
    ],
)
def test_bad_damper_input_raises_value_error_naming_the_parameter(kwargs, name):
    with pytest.raises(ValueError, match=name) as info:
        dm.evaluate_with_damper(DESIGN, 4, **kwargs)
    assert (
        "allowed" in str(info.value)
        or "not finite" in str(info.value)
        or "number" in str(info.value)
        or "must be" in str(info.value)
        or "not one of" in str(info.value)
    )


def test_bad_table_and_definition_input():
    with pytest.raises(ValueError, match="mu"):
        ch5.table_5_2_damper(0.2)
    with pytest.raises(ValueError, match="definition"):
        dm.evaluate_with_damper(DESIGN, 4).settling_time("fastest")
    with pytest.raises(ValueError, match="m2_kg"):
        dm.damper_matrices(DESIGN, 4, TunedMassDamper(0.0, 2.8, 0.29))
    with pytest.raises(ValueError, match="configuration"):
        dm.evaluate_with_damper(DESIGN, 7)
    with pytest.raises(ValueError, match="f1_range_hz"):
        tmd.added_damping_over_range(2.8, 0.29, (0.0, 3.0))
    with pytest.raises(ValueError, match="reference_point"):
        dm.stand_equivalent_sdof(DESIGN, 4, reference_point="Handle")


def test_mode_shape_table_labels_the_damper_coordinates():
    """The stand with a damper has 12 + d coordinates: its mode-shape table labels the 12 joint
    rotations and u1 .. ud, holds the same complex shapes as mode_shapes (exactly), and the bare
    stand's table is the stand's."""
    for directions, d in (("horizontal", 2), ("force", 1), ("3d", 3)):
        r = dm.evaluate_with_damper(DESIGN, 4, 3.22, 2.8, 0.29, directions)
        table = r.mode_shape_table()
        assert list(table.index) == [*[f"{j}{a}" for j in "OABC" for a in "xyz"], *[f"u{i + 1}" for i in range(d)]]
        np.testing.assert_array_equal(table.to_numpy(), r.mode_shapes[2])
        assert table.attrs["frequencies_hz"] == list(r.mode_shapes[0])
    assert dm.without_damper(DESIGN, 4).mode_shape_table().shape[0] == 12


def test_stroke_is_the_peak_relative_travel_by_time_stepping():
    """The damper's stroke (issue 17) against an independent route: the extended equations
    of motion stepped with scipy's Radau from the held equilibrium (u = 0 with gravity off),
    peak |u| over 0-20 s on a 2 ms grid; tolerance 1e-3 relative (the integrator's)."""
    from scipy.integrate import solve_ivp

    from microscope_support import load_design
    from microscope_support.damper import stand_damper
    from microscope_support.damper.parameters import TunedMassDamper

    result = stand_damper.stand_with_damper(load_design(), 4, TunedMassDamper(2.7, 2.59, 0.188))
    m = result.matrices
    n = m.mass.shape[0]
    b = m.microscope_jacobian.T @ result.force_n
    q0 = np.linalg.solve(m.stiffness, b * result.load(0.0))
    minv = np.linalg.inv(m.mass)

    def rhs(t, x):
        q, v = x[:n], x[n:]
        return np.concatenate([v, minv @ (b * result.load(t) - m.damping @ v - m.stiffness @ q)])

    t = np.arange(0.0, 20.0 + 1e-9, 0.002)
    sol = solve_ivp(
        rhs,
        (0.0, 20.0),
        np.concatenate([q0, np.zeros(n)]),
        t_eval=t,
        method="Radau",
        rtol=1e-9,
        atol=1e-12,
        max_step=0.002,
    )
    stepped_mm = 1e3 * np.abs(sol.y[m.n_stand : n]).max(axis=1)
    assert np.allclose(result.stroke_mm(), stepped_mm, rtol=1e-3, atol=1e-6)
    assert abs(q0[m.n_stand :]).max() < 1e-12  # no static travel of the damper


def test_balance_payload_adds_the_damper_to_the_microscope_range():
    from microscope_support import load_design
    from microscope_support.damper import stand_damper
    from microscope_support.damper.parameters import TunedMassDamper
    from microscope_support.design import practical_range

    damper = TunedMassDamper(2.7, 2.59, 0.188)
    out = stand_damper.balance_payload_kg(damper)
    low, high = practical_range("Mmic")
    assert (low, high) == (9.0, 12.0)  # section 4.3, data/design_variables.csv
    assert out["with_damper_range_kg"] == pytest.approx((low + 2.7, high + 2.7), rel=1e-12)
    assert out["added_pct_of_microscope"] == pytest.approx(100 * 2.7 / load_design()["Mmic"], rel=1e-12)
    assert out["added_pct_of_range"] == pytest.approx(90.0, rel=1e-12)


def test_hardware_table_of_the_practical_damper_matches_table_5_3():
    from microscope_support import data_files
    from microscope_support.damper import stand_damper
    from microscope_support.thesis import ch5

    practical = ch5.practical_damper()
    table = stand_damper.hardware_table({"none": None, "practical": practical}, None, (4, 1))
    assert list(table["damper"]) == ["practical"]  # the None entry is skipped
    row = table.iloc[0]
    thesis = data_files.read_table("table_5_3_practical_tmd").iloc[0]
    # Table 5.3 prints k2 = 997 N/m (m2 (2 pi f2)^2 = 996.6): rounding to the unit
    assert row["k2_n_per_m"] == pytest.approx(float(thesis["k2_n_per_m"]), abs=0.5)
    assert row["c2_n_s_per_m"] == pytest.approx(practical.damping_n_s_per_m, rel=1e-12)
    assert row["stroke_configuration"] in (4, 1)
    stroke = stand_damper.stand_with_damper(None, int(row["stroke_configuration"]), practical).stroke_mm().max()
    assert row["stroke_mm"] == pytest.approx(stroke, rel=1e-12) and row["stroke_mm"] > 0
    balance = stand_damper.balance_payload_kg(practical)
    assert (row["payload_low_kg"], row["payload_high_kg"]) == pytest.approx(balance["with_damper_range_kg"], rel=1e-12)
