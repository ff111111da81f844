# The numbered tables of ch3_validation.ipynb (microscope_support.book.chapters.ch3_validation), as
# microscope_support.book.tables.declared_table reads them: per table name its caption, its
# columns ([frame column, header in words with unit, format]) and optionally wide and align.
# The chapter fills the {fields}; a format is a format spec, "defined SPEC [MISSING]" (a
# number or "not defined"), "code" (code font) or a name of the chapter module's formats.
tab-static-points:
  caption: Table 3.1 (measured static deflection in z, configuration 4, F_z = −10 N) beside the model
    in both readings; ratio = measured / model.
  columns:
  - [point, Point]
  - [measured_mm, Measured (mm), .2f]
  - ['model_{reading}_mm', 'Model, {reading} (mm)', .3f]
  - ['ratio_{reading}', 'Ratio, {reading}', .2f]
  - ['model_{other}_mm', 'Model, {other} (mm)', .3f]
  - ['ratio_{other}', 'Ratio, {other}', .2f]
tab-static-com:
  caption: 'Table 3.2 reproduced: the thesis''s measured column, the same recomputed from Table 3.1 and
    their difference, the thesis''s modelled column, this model (difference against the thesis''s model;
    ratio = thesis measured / model) and the thesis''s own ratio.'
  columns:
  - [body, Centre of mass of]
  - [thesis_measured_mm, 'Measured, Table 3.2 (mm)', .2f]
  - [recomputed_measured_mm, Recomputed from Table 3.1 (mm), .3f]
  - [measured_difference_mm, Difference (mm), +.3f]
  - [thesis_model_mm, 'Modelled, Table 3.2 (mm)', .2f]
  - ['model_{reading}_mm', 'Model, {reading} (mm)', .3f]
  - ['model_{reading}_difference_pct', Difference (%), +.1f]
  - ['ratio_{reading}', 'Ratio, {reading}', .2f]
  - ['model_{other}_mm', 'Model, {other} (mm)', .3f]
  - [thesis_ratio, 'Ratio, Table 3.2', .2f]
  wide: true
tab-frequencies:
  caption: 'Natural frequencies of section 3.1.2: measured, the thesis''s model and this model ({reading}
    reading); errors against the measurement.'
  columns:
  - [mode, Mode]
  - [configuration, Configuration]
  - [measured_hz, Measured (Hz), .2f]
  - [thesis_model_hz, Thesis's model (Hz), .2f]
  - [model_hz, This model (Hz), .3f]
  - [thesis_model_error_pct, Thesis's model error (%), +.1f]
  - [model_error_pct, This model error (%), +.1f]
tab-damping:
  caption: 'Damping ratio of the first mode and the 2 % settling time of eq. 1.4.1 per configuration:
    Table 4.12 (its settling time recomputed from its frequency and damping ratio) and this model.'
  columns:
  - [configuration, Configuration]
  - [thesis_damping_pct, 'Damping ratio, Table 4.12 (%)', .1f]
  - [model_damping_pct, 'Damping ratio, this model (%)', .2f]
  - [damping_difference_pp, Difference (pp), +.2f]
  - [thesis_settling_time_s, 'Settling time, Table 4.12 (s)', .2f]
  - [model_settling_time_s, 'Settling time, this model (s)', .2f]
tab-stiffness-estimators:
  caption: 'Stiffness at the microscope from the SYNTHETIC staircase: Appendix E as written (C_disp =
    5/8.29 mm/V, loads typed as newtons), with the true weights, and with the nominal sensor scale; truth
    = the model''s static stiffness; tolerance ±{tolerance_pct:.2f} %.'
  columns:
  - [estimator, Estimator]
  - [conversion, Volts to millimetres]
  - [loads, Loads]
  - [estimate_n_per_m, Estimate (N/m), .0f]
  - [truth_n_per_m, Truth (N/m), .0f]
  - [error_pct, Error (%), +.3f]
  - [verdict, Against the tolerance]
  wide: true
tab-frequency-estimators:
  caption: 'First natural frequency recovered from the SYNTHETIC free decay by each estimator, against
    the truth (the model''s first mode); tolerance ±{tolerance:.2f} %.'
  columns:
  - [estimator, Estimator]
  - [source, Source]
  - [estimate, Estimate (Hz), .4f]
  - [truth, Truth (Hz), .4f]
  - [error, Error (%), +.3f]
  - [verdict, Against the tolerance]
tab-damping-estimators:
  caption: 'Damping ratio of the first mode recovered from the SYNTHETIC free decay by each estimator,
    against the truth (the model''s first mode); error in percentage points; tolerance ±{tolerance:.2f}
    pp.'
  columns:
  - [estimator, Estimator]
  - [source, Source]
  - [estimate, Estimate (%), .3f]
  - [truth, Truth (%), .3f]
  - [error, Error (pp), +.3f]
  - [verdict, Against the tolerance]
tab-errata-ch3:
  caption: 'Errata of chapter 3 and Appendix E: the printed value (or the quantity it is compared with)
    and the one recomputed from the thesis''s own numbers.'
  columns:
  - [location, Where]
  - [printed, Printed, .6g]
  - [recomputed, Recomputed, .6g]
  - [unit, Unit]
  - [note, Note]
  wide: true
tab-fumu-readings:
  caption: 'Candidate readings of the garbled Table 3.3: end mass and gravity form, the frequency of eq.
    3.2.1, its difference to the printed natural frequency and the frequency rounded as printed.'
  columns:
  - [end_mass_kg, End mass (kg), .1f]
  - [gravity, Gravity]
  - [natural_frequency_hz, Frequency (Hz), .3f]
  - [difference_hz, Difference (Hz), +.3f]
  - [rounded_hz, Rounded (Hz), .2f]
tab-fumu-methods:
  caption: 'Section 3.2: the FUMU measurement beside the analytical model, the linearised link, eq. 3.2.2
    integrated (exact record and SYNTHETIC laser record), the thesis''s printed Matlab result and the
    Adams listing; errors against the measurement.'
  columns:
  - [method, Method]
  - [source, Source]
  - [frequency_text, Frequency (Hz)]
  - [damping_text, Damping ratio (%)]
  - [frequency_error_pct, Frequency error (%), +.2f]
  - [damping_error_pp, Damping difference (pp), +.3f]
  wide: true
  align: [left, left, right, right, right, right]

