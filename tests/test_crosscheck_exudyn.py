"""The package's model against the stand built in Exudyn, an independent multibody code
(microscope_support.crosscheck; issue 12).

Cases: the thesis design in all six configurations of Table 2.1 and 25 seeded random
designs across the chapter 4 study ranges, each in all six configurations, in both readings
(312 comparisons, about 12 s; Exudyn's nonlinear static solve for the thesis design only); the 20 s release response by Exudyn's time integration for
two cases.

Tolerances (relative; normalisations in crosscheck/compare.py):
- M, K, C, point Jacobians, linear static deflections: 1e-12 (observed <= 6e-14);
- complex eigenvalues, frequencies: 1e-11 (observed <= 6e-13; the state matrix's eigenvalue
  condition allows ~1e-9); damping ratios 1e-12 absolute;
- Exudyn's nonlinear static solver: 2e-3 (finite rotations, observed <= 8e-4) and it must
  fall with the load like the load itself (second-order terms);
- the release response with a 1 ms step: 1e-3 of the peak (observed 4e-4). Along the force
  it is limited by the integrator: the difference must fall 3.5-5.5 times when the step
  halves from 2 ms (second order; 4.0 from 1 ms to 0.5 ms). Across the force Exudyn's finite
  rotations move the microscope by 1e-4..1e-3 of the peak whatever the step (observed 3e-4).
"""

import numpy as np
import pytest

pytest.importorskip("exudyn", reason="the Exudyn cross-check needs the optional package exudyn")

from microscope_support import load_design  # noqa: E402
from microscope_support.crosscheck import compare, exudyn_stand  # noqa: E402
from microscope_support.design import DesignError  # noqa: E402
from microscope_support.model import naming  # noqa: E402
from microscope_support.model.matrices import configuration_numbers, stand_matrices  # noqa: E402

READINGS = ("literal", "updated")
MATRIX_TOL = 1e-12
EIGEN_TOL = 1e-11
NONLINEAR_STATIC_TOL = 2e-3
RESPONSE_TOL = 1e-3


@pytest.fixture(scope="module")
def study():
    return compare.agreement_study(n_random=25, seed=12, response_cases=())


def _assert_linear_agreement(check):
    d = check.differences
    for key in ("mass", "stiffness", "damping", "point_jacobians", "static"):
        assert d[key] < MATRIX_TOL, (check.label, check.reading, check.configuration, key, d[key])
    assert d["eigenvalues"] < EIGEN_TOL, (check.label, check.reading, check.configuration, d["eigenvalues"])
    assert d["frequencies"] < EIGEN_TOL
    assert d["damping_ratios"] < MATRIX_TOL
    if check.label == "thesis design":
        assert d["static_nonlinear"] < NONLINEAR_STATIC_TOL
    else:
        assert "static_nonlinear" not in d  # run for the thesis design only (for information)


def test_thesis_design_in_all_configurations_both_readings(study):
    checks = [c for c in study.checks if c.label == "thesis design"]
    assert sorted((c.reading, c.configuration) for c in checks) == sorted(
        (r, k) for r in READINGS for k in configuration_numbers()
    )
    for check in checks:
        _assert_linear_agreement(check)
        # all 12 modes, each compared (Exudyn's eigenvalues come in conjugate pairs)
        assert check.exudyn["eigenvalues"].size == 12


def test_random_designs_across_the_study_ranges(study):
    checks = [c for c in study.checks if c.label.startswith("random design")]
    assert len(checks) == 25 * 6 * len(READINGS)
    for check in checks:
        _assert_linear_agreement(check)
    # the designs really vary: the first frequency spans more than 10 % over them
    f1 = [np.min(np.abs(c.package["eigenvalues"])) for c in checks if c.configuration == 4]
    assert max(f1) / min(f1) > 1.1


def test_agreement_table_one_row_per_quantity(study):
    table = compare.agreement_table(study)
    assert list(table["quantity"]) == [
        compare.QUANTITIES[k][0] for k in compare.QUANTITIES if not k.startswith("response")
    ]
    cases = table.set_index("quantity")["cases"]
    assert (cases.drop(compare.QUANTITIES["static_nonlinear"][0]) == len(study.checks)).all()
    assert cases[compare.QUANTITIES["static_nonlinear"][0]] == 2 * 6
    assert table["max_difference"].iloc[:-1].max() < EIGEN_TOL
    assert table.set_index("quantity").loc[compare.QUANTITIES["static_nonlinear"][0], "max_difference"] > 1e-5


def test_reading_is_built_into_exudyn_too():
    """Exudyn built from the updated reading differs from the literal package model (and
    agrees with the updated one): the comparison sees the reading."""
    updated, literal = load_design("updated"), load_design("literal")
    stand = exudyn_stand.build_stand(updated, 4)
    linear = exudyn_stand.linearise(stand)
    assert compare.relative_difference(linear.mass, stand_matrices(updated, 4).mass) < MATRIX_TOL
    assert compare.relative_difference(linear.mass, stand_matrices(literal, 4).mass) > 1e-3


def test_a_different_spring_frame_is_detected():
    """The comparison can fail: joint B's springs tilted with the Arm (a reading the book
    rejects) give a different Exudyn model in the tilted configurations."""
    design = load_design()
    frames = dict(naming.JOINT_SPRING_FRAMES, B="arm")
    stand = exudyn_stand.build_stand(design, 5, spring_frames=frames)
    linear = exudyn_stand.linearise(stand)
    package = stand_matrices(design, 5)
    assert compare.relative_difference(linear.mass, package.mass) > 1e-3
    # in configuration 4 (axis 3 = 0) the two frames coincide
    linear4 = exudyn_stand.linearise(exudyn_stand.build_stand(design, 4, spring_frames=frames))
    assert compare.relative_difference(linear4.mass, stand_matrices(design, 4).mass) < MATRIX_TOL


def test_geometry_matches_the_package_points():
    for reading in READINGS:
        design = load_design(reading)
        for c in configuration_numbers():
            geometry = exudyn_stand.stand_geometry(design, c)
            points = np.array([geometry["points"][p] for p in naming.POINTS])
            assert np.max(np.abs(points - stand_matrices(design, c).point_positions())) < 1e-14


def test_nonlinear_statics_fall_with_the_load():
    design = load_design()
    reference = compare.cross_check(design, 1).package["static"]
    full = exudyn_stand.nonlinear_static_deflections(design, 1)
    scaled = exudyn_stand.nonlinear_static_deflections(design, 1, force_n=np.array([0.0, 0.0, -0.1])) * 100
    big = compare.relative_difference(full, reference)
    small = compare.relative_difference(scaled, reference)
    assert 1e-5 < big < NONLINEAR_STATIC_TOL
    assert 50 < big / small < 200  # second order: 100x smaller at 1/100 of the load


@pytest.fixture(scope="module")
def responses():
    design = load_design()
    return (compare.response_check(design, 4, step_s=2e-3), compare.response_check(design, 4, step_s=1e-3))


def test_release_response_against_exudyn_integration(responses):
    coarse, fine = responses
    assert fine.time_s[0] == 0 and fine.time_s[-1] == pytest.approx(20.0)
    assert fine.time_s.size == 1001
    assert 1.0e-3 < fine.peak_m < 1.3e-3
    assert fine.difference < RESPONSE_TOL and fine.difference_all < RESPONSE_TOL
    # along the force, what limits it is the integrator's step: about second order (4x per
    # halving in the asymptotic range; 5x from 2 ms to 1 ms, where the modes above 20 Hz
    # are not yet in it)
    assert 3.5 < coarse.difference / fine.difference < 5.5
    # across the force Exudyn shows the second-order motion of finite rotations (the
    # linear model has none in configuration 4): it does not fall with the step
    transverse = np.abs(fine.exudyn[:2]).max()
    assert np.abs(fine.package[:2]).max() < 1e-15
    assert 1e-4 * fine.peak_m < transverse < 1e-3 * fine.peak_m
    assert np.abs(coarse.exudyn[:2]).max() == pytest.approx(transverse, rel=0.05)


def test_release_response_updated_reading():
    check = compare.response_check(load_design("updated"), 1, step_s=1e-3)
    assert check.difference < RESPONSE_TOL


def test_bad_input_is_named():
    with pytest.raises(DesignError, match="design must be a Design"):
        exudyn_stand.build_stand({"TOx": 1.0}, 4)
    with pytest.raises(DesignError, match="yoke_orientation"):
        exudyn_stand.stand_geometry(load_design(), 4, yoke_orientation="sideways")
    with pytest.raises(DesignError, match="spring frame of joint B"):
        exudyn_stand.stand_geometry(load_design(), 4, spring_frames=dict(naming.JOINT_SPRING_FRAMES, B="moon"))
    with pytest.raises(DesignError, match="configuration"):
        exudyn_stand.build_stand(load_design(), 7)
    with pytest.raises(ValueError, match="step_s"):
        exudyn_stand.release_response(load_design(), 4, step_s=0.0)
    with pytest.raises(ValueError, match="n = 0"):
        compare.random_designs(0)


def test_cost_table_has_both_routes():
    table = compare.cost_table(repeat=2)
    assert {"step", "exudyn_ms", "package_ms", "ratio"} <= set(table.columns)
    total = table[table["step"].str.startswith("per design")].iloc[0]
    assert total["exudyn_ms"] > 0 and total["package_ms"] > 0


def test_headline_differences(study):
    h = compare.headline_differences(study)
    assert h["cases"] == 312 and h["random_designs"] == 25 and h["integrations"] == 0
    assert h["matrices"] < MATRIX_TOL and h["eigenvalues"] < EIGEN_TOL and h["static"] < MATRIX_TOL
    assert 1e-5 < h["static_nonlinear"] < NONLINEAR_STATIC_TOL
    assert np.isnan(h["response"])


def test_agreement_study_takes_a_changed_design():
    design = load_design().with_values(Mmic=12.0)
    study = compare.agreement_study(
        n_random=0,
        readings=("literal",),
        configurations=(4,),
        response_cases=(),
        designs={"literal": design},
        nonlinear_static=False,
    )
    (check,) = study.checks
    assert check.label == "the design" and check.design["Mmic"] == 12.0
    assert check.differences["mass"] < MATRIX_TOL
    with pytest.raises(DesignError, match="reading"):
        compare.agreement_study(n_random=0, readings=("updated",), response_cases=(), designs={"updated": design})
