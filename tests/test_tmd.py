"""Tests of microscope_support.damper.two_mass against thesis chapter 5 (Tables 5.1-5.3, section 5.2).

Thesis values are read from data/ (data_files); tolerances are stated per test. Where a
printed number is not reproduced the test asserts the finding (erratum) explicitly.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import optimize

from microscope_support import data_files
from microscope_support.damper import two_mass as tmd

BODY_MASS_VARIABLE = {"Base": "M1", "Support": "M2", "Arm": "M3", "Yoke": "M4", "Microscope": "Mmic"}
MM = 1e-3


# ----------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def table_5_1() -> dict[str, float]:
    table = data_files.read_table("table_5_1_sdof")
    return dict(zip(table["quantity"], table["value"].astype(float)))


@pytest.fixture(scope="module")
def table_5_2():
    return data_files.read_table("table_5_2_optimal_tmd").set_index("mu")


@pytest.fixture(scope="module")
def table_5_3():
    return data_files.read_table("table_5_3_practical_tmd").iloc[0]


def _bodies(base_deflection_mm: float | None = None):
    """Masses [kg] (Table 2.2) and modelled CoM deflections [m] (Table 3.2), configuration 4."""
    table = data_files.read_table("table_3_2_com_deflection")
    masses = np.array([data_files.design_value(BODY_MASS_VARIABLE[body]) for body in table["body"]])
    deflections_mm = table["modelled_mm"].to_numpy(dtype=float).copy()
    if base_deflection_mm is not None:
        deflections_mm[list(table["body"]).index("Base")] = base_deflection_mm
    yoke_mm = float(table.loc[table["body"] == "Yoke", "modelled_mm"].iloc[0])
    force_n = float(table["force_z_n"].iloc[0])
    return masses, deflections_mm * MM, yoke_mm * MM, force_n


@pytest.fixture(scope="module")
def sdof():
    """Equivalent SDOF as in eq. 5.1.6 (unrounded base deflection 9.2E-03 mm)."""
    masses, deflections, yoke, force = _bodies(data_files.scalar("base_com_deflection_model_config4_mm"))
    zeta1 = data_files.scalar("damping_ratio_config4_pct") / 100.0
    return tmd.equivalent_sdof(masses, deflections, yoke, force, zeta1)


def _state_matrix(m1, k1, c1, m2, k2, c2) -> np.ndarray:
    """First-order state matrix of the dimensional two-mass system (independent of tmd)."""
    mass = np.diag([m1, m2])
    stiffness = np.array([[k1 + k2, -k2], [-k2, k2]])
    damping = np.array([[c1 + c2, -c2], [-c2, c2]])
    inverse = np.linalg.inv(mass)
    return np.block([[np.zeros((2, 2)), np.eye(2)], [-inverse @ stiffness, -inverse @ damping]])


def _physical(q, zeta2, mu, zeta1, m1=32.2, k1=10639.0):
    omega1 = np.sqrt(k1 / m1)
    m2 = mu * m1
    omega2 = q * omega1
    return m1, k1, 2 * zeta1 * m1 * omega1, m2, m2 * omega2**2, 2 * zeta2 * m2 * omega2, omega1


def _independent_added_damping(q, zeta2, mu, zeta1, definition):
    """Added damping from dimensional matrices: state-matrix eigenvalues, or solve() on a grid."""
    m1, k1, c1, m2, k2, c2, omega1 = _physical(q, zeta2, mu, zeta1)
    if definition == "eigenvalue":
        roots = np.linalg.eigvals(_state_matrix(m1, k1, c1, m2, k2, c2))
        return float(np.min(-roots.real / np.abs(roots))) - zeta1
    # peak of |X1 k1/F| on a dense grid, refined by a bounded scalar search around the top
    mass = np.diag([m1, m2])
    stiffness = np.array([[k1 + k2, -k2], [-k2, k2]])
    damping = np.array([[c1 + c2, -c2], [-c2, c2]])

    def amplitude(r: float) -> float:
        omega = r * omega1
        dynamic = stiffness - omega**2 * mass + 1j * omega * damping
        return abs(np.linalg.solve(dynamic, np.array([1.0, 0.0]))[0]) * k1

    grid = np.linspace(0.3, 2.0, 3401)
    values = np.array([amplitude(r) for r in grid])
    best = 0.0
    for index in np.argsort(values)[-6:]:
        low, high = grid[max(index - 1, 0)], grid[min(index + 1, grid.size - 1)]
        result = optimize.minimize_scalar(
            lambda r: -amplitude(r), bounds=(low, high), method="bounded", options={"xatol": 1e-10}
        )
        best = max(best, -result.fun, values[index])
    return 0.5 / best - zeta1


# ------------------------------------------------------------ Table 5.1 (section 5.1.1)
def test_table_5_1_reproduced_from_table_3_2_and_table_2_2(sdof, table_5_1):
    # tolerances: half a unit of the last printed digit (m1: 0.05 kg, f1: 0.005 Hz);
    # k1 to 1e-4 relative, because 10 N / 0.94 mm = 10638.3 N/m is printed as 10639
    assert sdof.mass_kg == pytest.approx(table_5_1["m1"], abs=0.05)
    assert sdof.stiffness_n_per_m == pytest.approx(table_5_1["k1"], rel=1e-4)
    assert sdof.natural_frequency_hz == pytest.approx(table_5_1["omega1"], abs=0.005)
    assert sdof.damping_ratio == pytest.approx(table_5_1["zeta1"], abs=1e-12)


def test_printed_k1_is_not_the_rounded_quotient(sdof, table_5_1):
    # erratum (minor): |Fz| / delta_Yoke = 10 / 0.94e-3 = 10638.30 N/m, which rounds to 10638
    assert round(sdof.stiffness_n_per_m) == table_5_1["k1"] - 1


def test_rounded_base_deflection_of_table_3_2_changes_m1_negligibly(sdof):
    # Table 3.2 prints the Base CoM deflection as 0.01 mm; eq. 5.1.6 uses 9.2E-03 mm
    masses, deflections, yoke, _ = _bodies()
    rounded = tmd.rayleigh_effective_mass(masses, deflections, yoke)
    assert abs(rounded - sdof.mass_kg) < 0.005  # kg (160 * ((0.01^2 - 0.0092^2) / 0.94^2) = 0.0028 kg)


def test_eq_5_1_8_omega_is_a_frequency_in_hz(table_5_1):
    # sqrt(10639 / 32.2) = 18.18 rad/s; only after division by 2 pi is it the printed 2.89
    omega = tmd.natural_angular_frequency_rad_s(table_5_1["k1"], table_5_1["m1"])
    assert omega == pytest.approx(18.177, abs=5e-3)
    assert abs(omega - table_5_1["omega1"]) > 10
    assert tmd.natural_frequency_hz(table_5_1["k1"], table_5_1["m1"]) == pytest.approx(table_5_1["omega1"], abs=0.005)


# ------------------------------------------------------------ Table 5.2 (section 5.1.2)
@pytest.mark.parametrize("mu", [0.10, 0.05, 0.01])
def test_eq_5_1_11_reproduces_table_5_2_q_opt(mu, sdof, table_5_2):
    # within half a unit of the printed third decimal (0.0005; the brief allowed 0.002)
    printed = table_5_2.loc[mu, "q_opt"]
    assert tmd.abubakar_farid_optimum(mu, sdof.damping_ratio).frequency_ratio == pytest.approx(printed, abs=5e-4)
    # Den Hartog's undamped q = 1/(1+mu) does not: the zeta1 correction is needed
    assert abs(tmd.den_hartog_optimum(mu).frequency_ratio - printed) > 0.002


@pytest.mark.parametrize("mu", [0.10, 0.05, 0.01])
def test_table_5_2_zeta2_needs_the_correction_outside_the_square_root(mu, sdof, table_5_2):
    printed = table_5_2.loc[mu, "zeta2_opt"]
    zeta1 = sdof.damping_ratio
    table_form = tmd.abubakar_farid_optimum(mu, zeta1, "table").damping_ratio
    as_printed = tmd.abubakar_farid_optimum(mu, zeta1, "as_printed").damping_ratio
    # sqrt(3mu/(8(1+mu))) + 0.1616 zeta1/(1+mu): within half a unit of the printed decimal
    assert table_form == pytest.approx(printed, abs=5e-4)
    # eq. 5.1.12 as printed (term inside the root) and Den Hartog eq. 5.1.10 both miss by > 0.003
    assert abs(as_printed - printed) > 0.003
    assert abs(tmd.den_hartog_optimum(mu).damping_ratio - printed) > 0.003


def test_no_single_zeta1_makes_eq_5_1_12_as_printed_give_table_5_2(table_5_2):
    # invert sqrt(3mu/(8(1+mu)) + 0.1616 zeta1/(1+mu)) for zeta1 over each printed rounding interval
    intervals = []
    for mu, printed in table_5_2["zeta2_opt"].items():
        bounds = [((z**2 - 3 * mu / (8 * (1 + mu))) * (1 + mu) / 0.1616) for z in (printed - 5e-4, printed + 5e-4)]
        intervals.append(bounds)
    lower = max(interval[0] for interval in intervals)
    upper = min(interval[1] for interval in intervals)
    assert lower > upper  # empty intersection: no zeta1 reproduces all three columns


@pytest.mark.parametrize("mu", [0.10, 0.05, 0.01])
def test_table_form_agrees_with_numerical_h_infinity_optimum_for_damped_structure(mu, sdof):
    zeta1 = sdof.damping_ratio
    numerical = tmd.h_infinity_optimum(mu, zeta1)
    fitted = tmd.abubakar_farid_optimum(mu, zeta1, "table")
    as_printed = tmd.abubakar_farid_optimum(mu, zeta1, "as_printed")
    # the curve fit of ref. [17] is accurate to 1e-3 in q and zeta2 here; the printed form is not
    assert fitted.frequency_ratio == pytest.approx(numerical.frequency_ratio, abs=1e-3)
    assert fitted.damping_ratio == pytest.approx(numerical.damping_ratio, abs=1e-3)
    assert abs(as_printed.damping_ratio - numerical.damping_ratio) > 5e-3


@pytest.mark.parametrize("mu", [0.10, 0.05, 0.01])
def test_table_5_2_physical_parameters(mu, sdof, table_5_2):
    row = table_5_2.loc[mu]
    tuning = tmd.abubakar_farid_optimum(mu, sdof.damping_ratio)
    parameters = tmd.tmd_parameters(
        sdof.mass_kg, sdof.natural_frequency_hz, mu, tuning.frequency_ratio, tuning.damping_ratio
    )
    decimals = {0.10: 0.005, 0.05: 0.005, 0.01: 0.0005}[mu]  # half a unit of the printed m2
    assert parameters.mass_kg == pytest.approx(row["m2_kg"], abs=decimals)
    # f2 within 0.3 % and k2 within 0.6 %: the mu = 0.10 column is low by 0.26 % / 0.5 % (see erratum test)
    assert parameters.frequency_hz == pytest.approx(row["omega2_hz"], rel=3e-3)
    assert parameters.stiffness_n_per_m == pytest.approx(row["k2_n_per_m"], rel=6e-3)
    # the printed k2 is consistent with the printed m2 and f2 to rounding (0.5 N/m)
    assert row["m2_kg"] * (2 * np.pi * row["omega2_hz"]) ** 2 == pytest.approx(row["k2_n_per_m"], abs=0.5)


def test_table_5_2_f2_for_mu_010_is_below_q_times_f1(sdof, table_5_2):
    # erratum: 0.8978 * 2.8925 Hz = 2.597 Hz rounds to 2.60, the table prints 2.59 (and k2 = 853
    # instead of 857 N/m follows from it); the other two columns round correctly
    tuning = tmd.abubakar_farid_optimum(0.10, sdof.damping_ratio)
    f2 = tuning.frequency_ratio * sdof.natural_frequency_hz
    assert round(f2, 2) == pytest.approx(2.60)
    assert f2 - table_5_2.loc[0.10, "omega2_hz"] > 0.005
    for mu in (0.05, 0.01):
        tuning = tmd.abubakar_farid_optimum(mu, sdof.damping_ratio)
        assert tuning.frequency_ratio * sdof.natural_frequency_hz == pytest.approx(
            table_5_2.loc[mu, "omega2_hz"], abs=0.005
        )


def test_table_5_3_stiffness(sdof, table_5_3):
    parameters = tmd.tmd_parameters(
        sdof.mass_kg,
        sdof.natural_frequency_hz,
        table_5_3["mu"],
        table_5_3["omega2_hz"] / sdof.natural_frequency_hz,
        table_5_3["zeta2"],
    )
    assert parameters.mass_kg == pytest.approx(table_5_3["m2_kg"], abs=0.005)
    assert parameters.frequency_hz == pytest.approx(table_5_3["omega2_hz"], rel=1e-12)
    assert parameters.stiffness_n_per_m == pytest.approx(table_5_3["k2_n_per_m"], abs=0.5)


# ------------------------------------------------------------- numerical optima
def _nishihara_asami_exact(mu: float) -> tuple[float, float]:
    """Closed-form exact H-infinity optimum for an undamped primary (Nishihara & Asami 2002)."""
    q = (2 / (1 + mu)) * np.sqrt(
        2 * (16 + 23 * mu + 9 * mu**2 + 2 * (2 + mu) * np.sqrt(4 + 3 * mu)) / (3 * (64 + 80 * mu + 27 * mu**2))
    )
    zeta2 = 0.25 * np.sqrt((8 + 9 * mu - 4 * np.sqrt(4 + 3 * mu)) / (1 + mu))
    return float(q), float(zeta2)


@pytest.mark.parametrize("mu", [0.10, 0.05, 0.01])
def test_h_infinity_optimum_undamped_structure(mu):
    optimum = tmd.h_infinity_optimum(mu, 0.0)
    den_hartog = tmd.den_hartog_optimum(mu)
    # Den Hartog's q = 1/(1+mu) within 1e-3 (actually within 4e-5)
    assert optimum.frequency_ratio == pytest.approx(den_hartog.frequency_ratio, abs=1e-3)
    # peak equals the fixed-point height sqrt(1 + 2/mu) within 1 % (0.02-0.15 % above it)
    assert optimum.objective == pytest.approx(np.sqrt(1 + 2 / mu), rel=1e-2)
    assert optimum.objective >= np.sqrt(1 + 2 / mu)
    # Den Hartog's zeta2 (eq. 5.1.10) is approximate: within 1 % but not the exact optimum
    assert optimum.damping_ratio == pytest.approx(den_hartog.damping_ratio, rel=1e-2)
    assert optimum.damping_ratio > den_hartog.damping_ratio
    # the exact closed form of the literature, to optimiser precision
    q_exact, zeta2_exact = _nishihara_asami_exact(mu)
    assert optimum.frequency_ratio == pytest.approx(q_exact, abs=1e-6)
    assert optimum.damping_ratio == pytest.approx(zeta2_exact, abs=1e-6)


@pytest.mark.parametrize("mu", [0.10, 0.05, 0.01])
def test_maximum_damping_optimum_undamped_structure(mu):
    optimum = tmd.maximum_damping_optimum(mu, 0.0)
    # coalescence of both modes: q = 1/(1+mu), zeta2 = sqrt(mu/(1+mu)), modal damping sqrt(mu)/2
    assert optimum.frequency_ratio == pytest.approx(1 / (1 + mu), abs=1e-6)
    assert optimum.damping_ratio == pytest.approx(np.sqrt(mu / (1 + mu)), abs=1e-6)
    assert optimum.objective == pytest.approx(np.sqrt(mu) / 2, abs=1e-8)


@pytest.mark.parametrize("mu", [0.10, 0.01])
def test_maximum_damping_optimum_damped_structure(mu, sdof):
    zeta1 = sdof.damping_ratio
    optimum = tmd.maximum_damping_optimum(mu, zeta1)
    # independent brute force: a 401 x 401 grid of spacing 2.5e-5 (q) x 5e-5 (zeta2) around it
    q, zeta2 = np.meshgrid(
        optimum.frequency_ratio + np.linspace(-5e-3, 5e-3, 401),
        optimum.damping_ratio + np.linspace(-1e-2, 1e-2, 401),
        indexing="ij",
    )
    values = tmd.minimum_modal_damping_ratio(q, zeta2, mu, zeta1)
    assert values.max() <= optimum.objective + 1e-12
    assert values.max() == pytest.approx(optimum.objective, abs=1e-3)
    best = np.unravel_index(int(np.argmax(values)), values.shape)
    assert q[best] == pytest.approx(optimum.frequency_ratio, abs=1e-4)
    assert zeta2[best] == pytest.approx(optimum.damping_ratio, abs=2e-4)
    # at the optimum the two modes coincide (double eigenvalue pair), both with the optimum damping
    roots = tmd.eigenvalues(optimum.frequency_ratio, optimum.damping_ratio, mu, zeta1)
    upper = roots[roots.imag > 0]
    assert upper.size == 2
    assert upper[0] == pytest.approx(upper[1], abs=1e-5)  # a double root splits by ~sqrt(residual)
    np.testing.assert_allclose(
        tmd.modal_damping_ratios(optimum.frequency_ratio, optimum.damping_ratio, mu, zeta1),
        optimum.objective,
        atol=1e-5,
    )


def test_peak_amplification_matches_dense_grid():
    rng = np.random.default_rng(20240501)
    q = rng.uniform(0.6, 1.3, 40)
    zeta2 = rng.uniform(0.02, 0.5, 40)
    mu = rng.uniform(0.01, 0.3, 40)
    zeta1 = rng.uniform(0.0, 0.06, 40)
    exact = tmd.peak_amplification(q, zeta2, mu, zeta1)
    r = np.linspace(0.0, 2.5, 250001)
    grid = np.abs(tmd.receptance(r[None, :], q[:, None], zeta2[:, None], mu[:, None], zeta1[:, None])).max(axis=1)
    # the grid can only under-estimate; with step 1e-5 it is within 1e-6 relative
    assert np.all(exact >= grid * (1 - 1e-12))
    np.testing.assert_allclose(exact, grid, rtol=1e-6)


def test_receptance_and_eigenvalues_match_dimensional_matrices():
    q, zeta2, mu, zeta1 = 0.93, 0.21, 0.08, 0.026
    m1, k1, c1, m2, k2, c2, omega1 = _physical(q, zeta2, mu, zeta1)
    expected = np.sort_complex(np.linalg.eigvals(_state_matrix(m1, k1, c1, m2, k2, c2)) / omega1)
    computed = np.sort_complex(tmd.eigenvalues(q, zeta2, mu, zeta1))
    np.testing.assert_allclose(computed, expected, rtol=1e-10)
    np.testing.assert_allclose(
        np.sort_complex(np.roots(tmd.characteristic_polynomial(q, zeta2, mu, zeta1))), expected, rtol=1e-10
    )
    r = 1.07
    dynamic = (
        np.array([[k1 + k2, -k2], [-k2, k2]])
        - (r * omega1) ** 2 * np.diag([m1, m2])
        + 1j * r * omega1 * np.array([[c1 + c2, -c2], [-c2, c2]])
    )
    x1 = np.linalg.solve(dynamic, np.array([1.0, 0.0]))[0] * k1
    assert complex(tmd.receptance(r, q, zeta2, mu, zeta1)) == pytest.approx(complex(x1), rel=1e-12)


def test_added_damping_definitions_reduce_to_the_bare_structure():
    # a tiny, far-detuned absorber leaves the SDOF: eigenvalue -> 0; amplification -> zeta1(sqrt(1-zeta1^2)-1)
    zeta1 = 0.026
    assert float(tmd.added_damping(5.0, 0.1, 1e-8, zeta1, "eigenvalue")) == pytest.approx(0.0, abs=1e-8)
    assert float(tmd.added_damping(5.0, 0.1, 1e-8, zeta1, "amplification")) == pytest.approx(
        zeta1 * (np.sqrt(1 - zeta1**2) - 1), abs=1e-8
    )


# ------------------------------------------- practical design, section 5.2 / figure 5.2
def _practical(table_5_3):
    f2 = table_5_3["omega2_hz"]
    q_range = (f2 / data_files.scalar("tmd_highest_frequency_hz"), f2 / data_files.scalar("tmd_lowest_frequency_hz"))
    return f2, table_5_3["zeta2"], table_5_3["mu"], q_range


PRACTICAL_CASES = [(definition, zeta1) for definition in tmd.ADDED_DAMPING_DEFINITIONS for zeta1 in (0.0, 0.026)]


@pytest.mark.parametrize("definition, zeta1", PRACTICAL_CASES)
def test_practical_design_added_damping_over_structure_frequencies(definition, zeta1, table_5_3):
    _, zeta2, mu, (q_low, q_high) = _practical(table_5_3)
    q = np.linspace(q_low, q_high, 801)
    computed = tmd.added_damping(q, zeta2, mu, zeta1, definition)
    # independent computation (dimensional matrices) at every 40th point, to 1e-7
    for index in range(0, q.size, 40):
        assert computed[index] == pytest.approx(
            _independent_added_damping(q[index], zeta2, mu, zeta1, definition), abs=1e-7
        )
    # the minimum sits at the low-frequency end of the range (f1 = 2.67 Hz, q = 1.049)
    assert int(np.argmin(computed)) == q.size - 1
    # the thesis claim "at least 6 % over the whole range" does not hold for either definition
    assert computed.min() < data_files.scalar("tmd_bierum_min_added_damping_pct") / 100.0


@pytest.mark.parametrize("definition", tmd.ADDED_DAMPING_DEFINITIONS)
def test_no_tuning_gives_6_percent_over_the_whole_range(definition, table_5_3):
    # even the best (f2, zeta2) for mu = 0.10, zeta1 = 0 stays below 6 % somewhere in 2.67-3.69 Hz
    f1 = np.linspace(data_files.scalar("tmd_lowest_frequency_hz"), data_files.scalar("tmd_highest_frequency_hz"), 201)
    mu = table_5_3["mu"]

    def negative_worst(x):
        f2, zeta2 = x
        return -float(tmd.added_damping(f2 / f1, zeta2, mu, 0.0, definition).min())

    best = min(
        (
            optimize.minimize(negative_worst, start, method="Nelder-Mead", options={"xatol": 1e-8, "fatol": 1e-10})
            for start in ([2.7, 0.25], [2.8, 0.3], [2.9, 0.2])
        ),
        key=lambda result: result.fun,
    )
    assert -best.fun < data_files.scalar("tmd_bierum_min_added_damping_pct") / 100.0
    # independent brute force over f2 in 2.6-2.9 Hz and zeta2 in 0.2-0.4 cannot beat the search
    f2_grid, zeta2_grid = np.meshgrid(np.linspace(2.6, 2.9, 31), np.linspace(0.2, 0.4, 41), indexing="ij")
    worst = tmd.added_damping(f2_grid[..., None] / f1, zeta2_grid[..., None], mu, 0.0, definition).min(axis=-1)
    assert worst.max() <= -best.fun + 1e-9
    assert worst.max() == pytest.approx(-best.fun, abs=5e-4)


def test_green_point_8_percent_holds_only_for_amplification_definition(table_5_3):
    _, zeta2, mu, _ = _practical(table_5_3)
    q = data_files.scalar("tmd_bierum_green_point_q")
    claimed = data_files.scalar("tmd_bierum_green_point_added_damping_pct") / 100.0
    amplification = float(tmd.added_damping(q, zeta2, mu, 0.0, "amplification"))
    eigenvalue = float(tmd.added_damping(q, zeta2, mu, 0.0, "eigenvalue"))
    # the diagram is read to about one percentage point: 8.1 % (amplification) vs 12.4 % (eigenvalue)
    assert amplification == pytest.approx(claimed, abs=0.005)
    assert amplification == pytest.approx(_independent_added_damping(q, zeta2, mu, 0.0, "amplification"), abs=1e-7)
    assert eigenvalue == pytest.approx(_independent_added_damping(q, zeta2, mu, 0.0, "eigenvalue"), abs=1e-9)
    assert abs(eigenvalue - claimed) > 0.03


def test_optimum_frequency_ratio_near_0_91(table_5_3):
    _, zeta2, mu, _ = _practical(table_5_3)
    claimed = data_files.scalar("tmd_bierum_optimum_q")
    # global optima (both criteria) for zeta1 = 0 sit at 1/(1+mu) = 0.909
    assert tmd.h_infinity_optimum(mu, 0.0).frequency_ratio == pytest.approx(claimed, abs=0.005)
    assert tmd.maximum_damping_optimum(mu, 0.0).frequency_ratio == pytest.approx(claimed, abs=0.005)
    # along the zeta2 = 0.29 line: the eigenvalue definition peaks at 0.909, the amplification one at 0.895
    q_eigenvalue, _ = tmd.best_frequency_ratio(zeta2, mu, 0.0, "eigenvalue")
    q_amplification, _ = tmd.best_frequency_ratio(zeta2, mu, 0.0, "amplification")
    grid = np.linspace(0.85, 0.95, 100001)
    for definition, found in (("eigenvalue", q_eigenvalue), ("amplification", q_amplification)):
        values = tmd.added_damping(grid, zeta2, mu, 0.0, definition)
        assert found == pytest.approx(grid[np.argmax(values)], abs=2e-6)
    assert q_eigenvalue == pytest.approx(claimed, abs=0.005)
    assert abs(q_amplification - claimed) > 0.01


def test_added_damping_table_is_tidy_and_consistent():
    table = tmd.added_damping_table()
    assert list(table.columns) == ["definition", "mu", "zeta1", "zeta2", "q", "added_damping"]
    assert len(table) == 2 * 2 * 7 * 141
    row = table[(table["definition"] == "amplification") & (table["zeta1"] == 0.026) & (table["zeta2"] == 0.29)].iloc[
        70
    ]
    assert row["added_damping"] == pytest.approx(
        float(tmd.added_damping(row["q"], 0.29, 0.10, 0.026, "amplification")), rel=1e-12
    )
    assert row["q"] == pytest.approx(0.95)


# --------------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    "call, parameter",
    [
        (lambda: tmd.den_hartog_optimum(0.0), "mu"),
        (lambda: tmd.den_hartog_optimum(1.5), "mu"),
        (lambda: tmd.den_hartog_optimum(np.nan), "mu"),
        (lambda: tmd.abubakar_farid_optimum(0.1, -0.01), "zeta1"),
        (lambda: tmd.abubakar_farid_optimum(0.1, np.inf), "zeta1"),
        (lambda: tmd.abubakar_farid_optimum(-0.1, 0.02), "mu"),
        (lambda: tmd.added_damping(0.9, -0.1, 0.1, 0.0), "zeta2"),
        (lambda: tmd.added_damping([0.9, np.nan], 0.2, 0.1, 0.0), "q"),
        (lambda: tmd.added_damping(0.0, 0.2, 0.1, 0.0), "q"),
        (lambda: tmd.peak_amplification(0.9, 0.2, 1.01, 0.0), "mu"),
        (lambda: tmd.tmd_parameters(-32.2, 2.89, 0.1, 0.9, 0.2), "structure_mass_kg"),
        (lambda: tmd.rayleigh_effective_mass([1.0, np.nan], [1.0, 2.0], 1.0), "masses_kg"),
        (lambda: tmd.equivalent_stiffness(10.0, 0.0), "deflection_m"),
        (lambda: tmd.equivalent_sdof([1.0], [1.0], 1.0, 10.0, -0.1), "zeta1"),
    ],
)
def test_bad_input_raises_value_error_naming_parameter(call, parameter):
    with pytest.raises(ValueError, match=parameter):
        call()


def test_error_message_states_value_and_range():
    with pytest.raises(ValueError, match=r"mu \(mass ratio m2/m1\) = 1\.5 is outside the allowed range \(0, 1\]"):
        tmd.den_hartog_optimum(1.5)
    with pytest.raises(ValueError, match="definition"):
        tmd.added_damping(0.9, 0.2, 0.1, 0.0, definition="modal")
