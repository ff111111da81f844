"""Global sensitivity (studies/sensitivity.py).

The Sobol wiring is checked on the Ishigami function, whose indices are known in closed
form; on the stand model, the top of the ranking must not depend on the seed.
"""

import math

import numpy as np
import pytest
from SALib.test_functions import Ishigami

from microscope_support import load_design
from microscope_support.studies import sensitivity
from microscope_support.dynamics import performance


def _ishigami_indices(a=7.0, b=0.1):
    """Closed-form first-order and total indices of the Ishigami function on [-pi, pi]^3."""
    v1 = 0.5 * (1 + b * math.pi**4 / 5) ** 2
    v2 = a**2 / 8
    v13 = b**2 * math.pi**8 * (1 / 18 - 1 / 50)
    v = v1 + v2 + v13
    return np.array([v1, v2, 0.0]) / v, np.array([v1 + v13, v2, v13]) / v


def test_ishigami_indices_are_recovered():
    """N = 4096: every index within 0.03 of its closed form, and inside 2x its 95 % interval."""
    s1, st = _ishigami_indices()
    table = sensitivity.sobol_indices(
        Ishigami.evaluate, ["x1", "x2", "x3"], [(-math.pi, math.pi)] * 3, n_samples=4096, seed=11
    )["y"]
    assert np.all(np.abs(table["S1"] - s1) <= 0.03), table
    assert np.all(np.abs(table["ST"] - st) <= 0.03), table
    assert np.all(np.abs(table["S1"] - s1) <= 2 * table["S1_conf"] + 1e-3)
    assert np.all(np.abs(table["ST"] - st) <= 2 * table["ST_conf"] + 1e-3)
    # the x1-x3 interaction that a one-at-a-time study misses
    assert table.loc["x3", "interaction"] == pytest.approx(st[2] - s1[2], abs=0.03)


def test_same_seed_same_numbers():
    args = (Ishigami.evaluate, ["x1", "x2", "x3"], [(-math.pi, math.pi)] * 3)
    a = sensitivity.sobol_indices(*args, n_samples=256, seed=2)["y"]
    b = sensitivity.sobol_indices(*args, n_samples=256, seed=2)["y"]
    assert a.equals(b)


def test_sample_size_must_be_a_power_of_two():
    with pytest.raises(ValueError, match="n_samples = 100 must be a power of 2"):
        sensitivity.model_sensitivity(100)
    with pytest.raises(ValueError, match="bounds of 'x'"):
        sensitivity.sobol_problem(["x"], [(1.0, 1.0)])


def test_model_problem_is_the_chapter_4_box_with_ties():
    problem = sensitivity.model_problem()
    assert problem["num_vars"] == 44
    bounds = dict(zip(problem["names"], problem["bounds"]))
    assert bounds["TAy"] == pytest.approx([0.8 * 55500.0, 1.2 * 55500.0])
    assert bounds["CoM3"] == pytest.approx([0.1, 0.9])
    x = sensitivity.sobol_sample(problem, 8, seed=1)
    table = sensitivity.sample_parameter_table(problem, x, load_design())
    assert np.array_equal(table["TOz"], table["TOx"]) and np.array_equal(table["3-Izz"], table["3-Iyy"])
    assert np.all(table["Fz"] == load_design()["Fz"])


@pytest.fixture(scope="module")
def two_seeds():
    return [sensitivity.model_sensitivity(128, seed=seed, objective_configuration=None) for seed in (11, 12)]


def test_top_of_the_ranking_is_stable_across_seeds(two_seeds):
    """N = 128, seeds 11 and 12: the same first variable, and the same sets of the top 4 and
    top 7 by S_T (the order inside a set may differ where the intervals overlap)."""
    a, b = (r["mean_settling_time_s"] for r in two_seeds)
    assert a.index[0] == b.index[0]
    assert set(a.index[:4]) == set(b.index[:4])
    assert set(a.index[:7]) == set(b.index[:7])


def test_model_outputs_are_the_engine_values(two_seeds):
    result = two_seeds[0]
    assert result["n_designs"] == 128 * (44 + 2)
    x = sensitivity.sobol_sample(result["problem"], 128, seed=11)[:3]
    table = sensitivity.sample_parameter_table(result["problem"], x, load_design())
    for i in range(3):
        design = load_design().with_values(table.iloc[i].to_dict())
        assert result["outputs"]["mean_settling_time_s"].iloc[i] == pytest.approx(
            performance.mean_settling_time_s(design), rel=1e-9
        )


def test_ranking_marks_separated_intervals(two_seeds):
    table = two_seeds[0]["mean_settling_time_s"]
    assert list(table["rank"]) == list(range(1, 45))
    assert np.all(np.diff(table["ST"].to_numpy()) <= 0)
    for k in range(len(table) - 1):
        low = table["ST"].iloc[k] - table["ST_conf"].iloc[k]
        high = table["ST"].iloc[k + 1] + table["ST_conf"].iloc[k + 1]
        assert table["separated_from_next"].iloc[k] == (low > high)
    assert 0 <= sensitivity.ranks_resolved(table) <= 10


def test_practical_ranges_are_the_optimisation_box():
    """Issue 17: the Sobol analysis can run over section 4.3's practical ranges, the lengths
    it fixes (and the microscope mass) left out: exactly the optimisation's free variables."""
    from microscope_support.studies import optimisation

    problem = sensitivity.model_problem(ranges="practical")
    box = optimisation.practical_bounds()
    assert problem["names"] == list(box.index)
    assert np.allclose(problem["bounds"], box[["lower", "upper"]].to_numpy(), rtol=0, atol=0)
    assert not {"L1", "L2", "L3", "L4", "Mmic"} & set(problem["names"])
    with pytest.raises(ValueError, match="ranges = 'narrow' must be one of"):
        sensitivity.model_problem(ranges="narrow")


def test_practical_sobol_indices_cover_only_the_practical_variables():
    out = sensitivity.model_sensitivity(16, 1, ranges="practical", objective_configuration=None, progress=False)
    table = out["mean_settling_time_s"]
    assert set(table.index) == set(sensitivity.model_problem(ranges="practical")["names"])
    assert out["n_designs"] == 16 * (len(table) + 2)
    assert (table["ST"] > -0.05).all()  # total indices are non-negative up to sampling error
