"""The parameters of the chapter notebooks, each declared once: name, type, default, allowed
values and meaning (pydantic models, one per chapter). The PARAMS check, each notebook's
check cell, its ``parameters`` cell and both parameter pages come from these models
(:mod:`microscope_support.book.parameters`)."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import AfterValidator, BaseModel, ConfigDict, Field
from pydantic_core import PydanticCustomError

__all__ = ["Chapter", "CHAPTERS"]


def _power_of_two(value: int) -> int:
    if value < 1 or value & (value - 1):
        raise PydanticCustomError("power_of_two", "not a power of 2")
    return value


def _p(default: Any, what: str, low: float | None = None, high: float | None = None) -> Any:
    """A field: its default, its meaning and (for a number) its inclusive range."""
    return Field(default, ge=low, le=high, description=what)


Configuration = Annotated[int, Field(ge=1, le=6)]  # Table 2.1
MassRatio = Annotated[float, Field(ge=0.005, le=0.5)]
MicroscopeMassKg = Annotated[float, Field(ge=1, le=50)]
PowerOfTwo = Annotated[int, AfterValidator(_power_of_two), Field(json_schema_extra={"powerOfTwo": True})]


class Chapter(BaseModel):
    """Parameters every chapter has. Strict: an int is no bool, a number no string; defaults checked.

    Parameters
    ----------
    design_overrides, reading
        The design variables changed (name -> SI value) and the model reading.
    """

    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, validate_default=True)
    design_overrides: dict = _p({}, "design variable name -> value (SI), see the page on re-running")
    reading: Literal["literal", "updated"] = _p("literal", "model reading of the thesis text")


class Ch2Model(Chapter):
    configurations: list[Configuration] = _p([1, 4], "configurations whose release responses are drawn")
    mode_shape_count: int = _p(12, "modes of configuration 1 drawn (of configuration 4: at most 4)", 1, 12)
    animate_first_mode: bool = _p(True, "an animation of the first modes of configuration 4")
    crosscheck_random_designs: int = _p(2, "random designs per reading checked against Exudyn", 0, 25)


class Ch3Validation(Chapter):
    synthetic_configuration: int = _p(4, "configuration of the synthetic records (Appendix E's: straight)", 1, 6)
    synthetic_duration_s: float = _p(12.0, "free decay recorded after the release [s]", 2, 60)
    synthetic_noise_std_um: float = _p(2.0, "white noise of the synthetic laser [um]", 0, 50)
    synthetic_resolution_um: float = _p(3.1, "quantum of the synthetic laser [um] (section 3.1)", 0, 50)
    seed: int = _p(20170302, "seed of the synthetic noise (data/synthetic_laser.csv)", 0, 4294967295)
    padding_factor: int = _p(8, "zero padding of the interpolated spectral peak", 1, 64)
    fit_modes: int = _p(2, "modes of the multi-mode damped-sine fit", 1, 4)
    frequency_tolerance_pct: float = _p(0.5, "stated tolerance of the frequency estimators [%]", 0, 100)
    damping_tolerance_pp: float = _p(0.1, "stated tolerance of the damping estimators [points]", 0, 100)
    stiffness_tolerance_pct: float = _p(0.5, "stated tolerance of the stiffness estimators [%]", 0, 100)


class Ch4DesignStudies(Chapter):
    configurations: list[Configuration] = _p([], "configurations averaged in sections 4.2-4.4 (empty: all)")
    levels: int = _p(5, "levels per variable in the one-at-a-time studies (section 4.1)", 2, 21)
    yoke_length_levels: int = _p(9, "levels of the Yoke length study (section 4.1.1 uses nine)", 2, 21)
    run_optimisation: bool = _p(True, "run the optimisation beyond the thesis")
    optimisation_variants: bool = _p(True, "also run its three variants (masses, softer joints, free masses)")
    optimisation_starts: int = _p(2, "SLSQP starts (the initial design plus Latin-hypercube points)", 1, 20)
    run_sensitivity: bool = _p(True, "run the Sobol analysis beyond the thesis")
    sobol_samples: PowerOfTwo = _p(256, "base sample N of the Sobol analysis (N x 46 designs)", 8, 4096)
    seed: int = _p(1, "seed of the Sobol sample and of the optimisation starts", 0, 1000000)
    n_jobs: int = _p(1, "worker processes for the sweeps (the book builds two chapters at once)", 1, 2)


class Ch5TunedMassDamper(Chapter):
    mass_ratios: list[MassRatio] = _p([0.1, 0.05, 0.01], 'mass ratios of the "optimal" dampers (Table 5.2)')
    configurations: list[Configuration] = _p([1, 2, 3, 4, 5, 6], "configurations in the tables and means")
    microscope_masses_kg: list[MicroscopeMassKg] = _p([9.0, 10.0, 12.0], "microscope masses of the worst case (4.3)")
    directions: Literal["horizontal", "force", "3d"] = _p("horizontal", "damper directions")
    run_robust_design: bool = _p(True, "optimise the worst-case damper (the slowest part of the chapter)")
    robust_mass_ratios: list[MassRatio] = _p([0.1, 0.05, 0.01], "mass ratios of the robust designs")
    tradeoff_mass_ratios: list[MassRatio] = _p([0.005, 0.01, 0.02, 0.05, 0.1, 0.15], "ratios of the trade-off curve")
    robust_grid_f2: int = _p(9, "grid points in f2 before the local search", 3, 40)
    robust_grid_zeta2: int = _p(7, "grid points in zeta2 before the local search", 3, 40)
    sensitivity_grid: int = _p(11, "points per axis of the detuning / degradation map", 3, 41)
    bode_points: int = _p(600, "frequencies of the Bode plot", 100, 5000)


#: Chapter notebook stem -> its parameters.
CHAPTERS: dict[str, type[Chapter]] = {
    "ch2_model": Ch2Model,
    "ch3_validation": Ch3Validation,
    "ch4_design_studies": Ch4DesignStudies,
    "ch5_tuned_mass_damper": Ch5TunedMassDamper,
}
