# The numbered tables of ch5_tuned_mass_damper.ipynb (microscope_support.book.chapters.ch5_tuned_mass_damper), as
# microscope_support.book.tables.declared_table reads them: per table name its caption, its
# columns ([frame column, header in words with unit, format]) and optionally wide and align.
# The chapter fills the {fields}; a format is a format spec, "defined SPEC [MISSING]" (a
# number or "not defined"), "code" (code font) or a name of the chapter module's formats.
tab-sdof:
  caption: Table 5.1 of the thesis beside eq. 5.1.6-5.1.8 with the thesis's own numbers (Table 3.2), with
    the model's static deflections (configuration 4) and with the model's first mode.
  columns:
  - [quantity, Quantity]
  - [thesis, Thesis]
  - [numbers, From Table 3.2]
  - [model, Model]
  - [diff, Model vs thesis (%)]
  - [modal, 'Model, first mode']
tab-rayleigh:
  caption: 'The terms of eq. 5.1.6 from the model (configuration 4): each body''s mass, the z deflection
    of its centre of mass under the force and its contribution to the effective mass at the Yoke''s centre
    of mass.'
  columns:
  - [body, Body]
  - [mass_kg, Mass (kg), .3g]
  - [deflection_mm, Deflection (mm), .4f]
  - [effective_mass_kg, Contribution (kg), .3f]
tab-table-5-2:
  caption: 'Table 5.2 ("optimal" dampers, configuration 4) beside Abubakar and Farid''s tuning on the
    thesis''s SDOF (Table 5.1) and on the model''s SDOF; the last two rows of each mass ratio are the
    damping ratio of eq. 5.1.12 as printed and Den Hartog''s eq. 5.1.10 (a dash: not in the thesis).'
  columns:
  - [mu, Mass ratio μ]
  - [quantity, Quantity]
  - [thesis, Thesis]
  - [numbers, From Table 5.1]
  - [diff, Difference (%)]
  - [model, Model's SDOF]
tab-module-range:
  caption: 'First natural frequency of the stand without damper per configuration and microscope mass
    (sections 4.3 and 5.2: 3.69 Hz for configuration 2 with 9 kg, 2.67 Hz for configuration 6 with 12
    kg), beside Table 4.12 (10 kg).'
  columns:
  - [configuration, Configuration]
  - [thesis, 'Thesis, 10 kg (Hz)', .2f]
tab-six-percent:
  caption: 'The claim of section 5.2 checked: the smallest added damping of the practical damper ($f_2$
    = 2.80 Hz, $\zeta_2$ = 0.29, $\mu$ = 0.10) over 2.67-3.69 Hz, where it occurs, the band of structure
    frequencies over which it is at least {claim_pct:g} % and whether the claim holds.'
  columns:
  - [definition, Added damping]
  - [zeta1_text, ζ1]
  - [min_pct, Smallest (%), .2f]
  - [f1_at_min_hz, At f1 (Hz), .2f]
  - [f1_covered_low_hz, '{claim_pct:g} % from (Hz)', .2f]
  - [f1_covered_high_hz, to (Hz), .2f]
  - [verdict, The claim]
tab-table-5-4:
  caption: 'Table 5.4 reproduced: the model with the practical damper of Table 5.3 beside the thesis (first
    natural frequency and its damping ratio, differences in Hz and percentage points).'
  columns:
  - [configuration, Configuration]
  - [thesis_f1_hz, Thesis f1 (Hz), .2f]
  - [model_f1_hz, Model f1 (Hz), .3f]
  - [f1_diff_hz, Difference (Hz), +.3f]
  - [thesis_zeta_pct, Thesis ζ (%), .1f]
  - [model_zeta_pct, Model ζ (%), .2f]
  - [zeta_diff_pp, Difference (pp), +.2f]
tab-optimal-six:
  caption: The "optimal" damper of Table 5.2 ($\mu$ = {mu_text}) in the configurations, beside
    Table 5.4's practical damper.
  columns:
  - [configuration, Configuration]
  - [thesis_f1_hz, 'Practical, thesis f1 (Hz)', .2f]
  - [model_f1_hz, 'Optimal, model f1 (Hz)', .3f]
  - [thesis_zeta_pct, 'Practical, thesis ζ (%)', .1f]
  - [model_zeta_pct, 'Optimal, model ζ (%)', .2f]
tab-directions:
  caption: 'The practical damper with its springs in the horizontal plane (two DOFs), along the force
    only, and in three directions: first mode and settling times by three of the definitions below.'
  columns:
  - [directions, Directions]
  - [configuration, Configuration]
  - [first_frequency_hz, f1 (Hz), .3f]
  - [damping_ratio_pct, ζ (%), .2f]
  - [settling_first_mode_s, First mode (s), defined .2f]
  - [settling_envelope_s, Envelope (s), defined .2f]
  - [settling_measured_s, Measured (s), defined .2f]
tab-mean-settling:
  caption: 'Mean 2 % settling time over the configurations by each definition, without damper, with the
    practical damper and with the optimal dampers of Table 5.2; the thesis''s values (eq. 1.4.1 on the
    first mode) and the changes relative to the stand without damper (a dash: not in the thesis).'
  columns:  # one column per damper follows (ch5_tuned_mass_damper.mean_settling_table)
  - [what, Settling time]
tab-release-modes:
  caption: 'The lowest modes of the release response of configuration {configuration} with the practical
    damper: frequency, damping ratio, decay rate ζω, amplitude in the microscope''s displacement relative
    to the release amplitude, whether it reaches the 2 % band, and its eq. 1.4.1 time.'
  columns:
  - [frequency_hz, Frequency (Hz), .3f]
  - [damping_ratio, Damping ratio, .4f]
  - [decay_rate_per_s, Decay rate (1/s), .3f]
  - [relative_amplitude, Relative amplitude, .4f]
  - [reaches, 2 % band]
  - [eq_1_4_1_s, Eq. 1.4.1 (s), defined .2f]
tab-definitions:
  caption: 'The practical damper in each configuration: first mode and the settling time by each definition.'
  columns:
  - [configuration, Configuration]
  - [first_frequency_hz, f1 (Hz), .3f]
  - [damping_ratio_pct, ζ (%), .2f]
tab-damper-hardware:
  caption: 'What each damper asks of the hardware: spring and damper per direction, the stroke (peak travel
    of the damper mass relative to the Yoke under the load of eq. 2.1.1, the largest over the configurations,
    in the configuration named), and the payload the weight balancing must then carry (the microscope''s
    9-12 kg of section 4.3 plus m2); the last column is m2 as a share of the 3 kg the balancing already
    adjusts for.'
  columns:
  - [damper, Damper]
  - [m2_kg, 'Mass m2 [kg]', .2f]
  - [f2_hz, 'f2 [Hz]', .3f]
  - [zeta2, ζ2, .3f]
  - [k2_n_per_m, 'Spring k2 [N/m]', .0f]
  - [c2_n_s_per_m, 'Damper c2 [N s/m]', .1f]
  - [stroke_mm, 'Stroke [mm]', .2f]
  - [stroke_configuration, In configuration, d]
  - [payload_low_kg, 'Balanced payload from [kg]', .1f]
  - [payload_high_kg, 'to [kg]', .1f]
  - [added_pct_of_range, 'm2 against the 9-12 kg range [%]', .0f]
tab-robust:
  caption: 'Dampers compared over all cases (configurations and microscope masses), re-evaluated case
    by case: worst envelope and worst measured settling time, the case of the worst envelope time (configuration,
    microscope mass) and the mean envelope time.'
  columns:
  - [label, Damper]
  - [m2_kg, m2 (kg), .2f]
  - [f2_hz, 'f2 [Hz]', .3f]
  - [zeta2, ζ2, .3f]
  - [worst_envelope_s, Worst envelope (s), defined .2f]
  - [worst_measured_s, Worst measured (s), defined .2f]
  - [worst_case, 'Worst case (configuration, microscope)']
  - [mean_envelope_s, Mean envelope (s), defined .2f]
tab-tradeoff:
  caption: 'The robust designs of the trade-off: tuning, worst-case settling time, the worst case (configuration,
    microscope mass) and the number of worst-case evaluations of the search.'
  columns:
  - [mu_text, Mass ratio μ]
  - [m2_kg, m2 (kg), .3f]
  - [f2_hz, 'f2 [Hz]', .3f]
  - [zeta2, ζ2, .3f]
  - [worst_case_s, Worst case (s), defined .2f]
  - [worst_case, 'Worst case (configuration, microscope)']
  - [evaluations, Evaluations, d]

