"""The batch engine (src/microscope_support/dynamics/engine.py): what it refuses, what it
returns where a measure is not defined, and its fast S.

Tolerances: the fast S against Result.objective_s_mm to 1e-12 relative (the same exact
response at fewer output times); the static deflection of an overdamped design against
evaluate() of the same stiffnesses to 1e-12 (the static deflection does not depend on the
damping).
"""

import numpy as np
import pytest

from microscope_support.dynamics import metrics

from microscope_support import evaluate, load_design
from microscope_support.design import DesignError
from microscope_support.dynamics import engine
from microscope_support.studies import sweeps

pytestmark = pytest.mark.filterwarnings("ignore:.*practical range")

#: A damping of every joint at which every mode of the stand is overdamped (checked below).
OVERDAMPING_NM_S_PER_RAD = 3.0e4


def _overdamped():
    design = load_design()
    return {name: OVERDAMPING_NM_S_PER_RAD for name in design if name.startswith("z")}


def test_fast_s_equals_the_full_response_for_both_velocity_measures():
    for measure in ("force_direction", "magnitude"):
        for c in (1, 4):
            r = evaluate(load_design(), c, velocity_measure=measure)
            # S summed over the whole response on the thesis's grid (x, y, z), independently of
            # the engine's shortcut (the window only, the one velocity S uses).
            full = r.response()
            expected = metrics.objective_s(full.time_s, r.velocity_for_objective(full), r.t_end_s, r.t_step_s) * 1e3
            assert r.objective_s_mm == pytest.approx(expected, rel=1e-12), (measure, c)


def test_a_design_without_underdamped_mode_gives_nan_not_an_error():
    """eq. 1.4.1 has no first mode: settling time, frequency and damping ratio are NaN; the
    static deflection is still the stiffnesses' (the same as the initial design's)."""
    changes = _overdamped()
    with pytest.raises(DesignError, match="every mode is overdamped"):
        evaluate(load_design().with_values(changes), 4)
    table = sweeps.parameter_table([{}, changes])
    out = engine.evaluate_rows(tuple(table.columns), table.to_numpy(), (1, 4), objective=False)
    assert np.all(np.isfinite(out[0, :, 1:]))
    assert np.all(np.isnan(out[1, :, 1:4]))
    for k, c in enumerate((1, 4)):
        assert out[1, k, 4] == pytest.approx(evaluate(load_design(), c).static_deflection_mm, rel=1e-12)
    reference = engine.evaluate_rows(tuple(table.columns), table.to_numpy(), (4,), objective=False, vectorised=False)
    assert np.all(np.isnan(reference[1, 0, :]))


def test_a_study_through_undefined_levels_completes():
    """A one-at-a-time study of a design without underdamped mode: NaN measures, a trend
    table with undefined signs, no exception."""
    design = load_design().with_values(_overdamped())
    study = sweeps.one_at_a_time(["TAy", "CoM3"], 3, configurations=(4,), design=design, objective=False)
    assert study["settling_time_s"].isna().all()
    trends = sweeps.trend_table(study, "settling_time_s", 4)
    assert trends["sign"].isna().all() and (trends["defined_levels"] == 0).all()
    static = sweeps.trend_table(study, "static_deflection_mm", 4)
    assert static.loc["TAy", "sign"] == -1  # a stiffer joint A deflects less


def test_bad_rows_are_refused_naming_the_row_and_the_variable():
    _, table = sweeps.one_at_a_time_table(["TAy"], 2)
    renamed = table.rename(columns={"TAy": "TAyy"})
    with pytest.raises(DesignError, match=r"row 0: unknown design variable 'TAyy'; did you mean 'TAy'"):
        engine.evaluate_parameter_table(renamed)
    with pytest.raises(DesignError, match="force_n"):
        engine.evaluate_parameter_table(table, (4,), force_n=(0.0, 0.0, 0.0))
    zero = table.copy()
    zero.loc[1, "Fz"] = 0.0
    with pytest.raises(DesignError, match="row 1: the force"):
        engine.evaluate_parameter_table(zero, (4,))
    with pytest.raises(DesignError, match="configuration 7"):
        engine.evaluate_parameter_table(table, (4,), objective=(7,))
    with pytest.raises(ValueError, match="n_jobs"):
        engine.evaluate_parameter_table(table, (4,), n_jobs=0)


def test_objective_only_in_the_configurations_asked_for():
    _, table = sweeps.one_at_a_time_table(["TAy"], 2)
    frame = engine.evaluate_parameter_table(table, (1, 4), objective=(4,))
    assert frame.loc[frame["configuration"] == 1, "objective_s_mm"].isna().all()
    assert frame.loc[frame["configuration"] == 4, "objective_s_mm"].notna().all()
    assert list(frame.columns) == ["design", "configuration", *engine.MEASURES]


def test_default_configurations_are_those_of_table_2_1():
    from microscope_support.model.matrices import configuration_numbers

    _, table = sweeps.one_at_a_time_table(["TAy"], 2)
    frame = engine.evaluate_parameter_table(table, objective=False)
    assert tuple(frame["configuration"].unique()) == configuration_numbers()
