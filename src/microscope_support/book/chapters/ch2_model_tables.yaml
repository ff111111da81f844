# The numbered tables of ch2_model.ipynb (microscope_support.book.chapters.ch2_model), as
# microscope_support.book.tables.declared_table reads them: per table name its caption, its
# columns ([frame column, header in words with unit, format]) and optionally wide and align.
# The chapter fills the {fields}; a format is a format spec, "defined SPEC [MISSING]" (a
# number or "not defined"), "code" (code font) or a name of the chapter module's formats.
tab-crosscheck:
  caption: 'The model against the same stand built in Exudyn, an independent multibody code: the largest
    and median relative difference of each quantity over the cases compared, and what limits the agreement.'
  columns:
  - [quantity, Quantity]
  - [cases, Cases, d]
  - [max_difference, Largest difference, .1e]
  - [median_difference, Median difference, .1e]
  - [limited_by, Limited by]
  wide: true
tab-table-2-1:
  caption: 'The six configurations of the stand (thesis Table 2.1) and the angles the model uses: Table
    2.2''s initial axis1 = axis2 = −π/2 is configuration 1, so the model''s axes 1 and 2 are the negatives
    of Table 2.1''s (the mirror image gives the same modes).'
  columns:
  - [configuration, Configuration, .0f]
  - [name, Name]
  - [axis1_2_deg, Axes 1 and 2 (°), .0f]
  - [axis3_deg, Axis 3 (°), +.0f]
  - [model_axis1_2_deg, 'Model: axes 1 and 2 (°)', .0f]
  - [model_axis3_deg, 'Model: axis 3 (°)', +.0f]
tab-table-2-2:
  caption: The design variables of the model and their initial values (thesis Table 2.2, in SI units,
    and the Support's inclination of section 4.1.1), from `data/design_variables.csv`. The notes say how
    the model reads a value where it is not taken as printed.
  columns:
  - [name, Variable, code]
  - [value, Value, sci]
  - [unit, Unit]
  - [what, What it is]
  - [source, Thesis source]
  - [note, Notes]
  wide: true
  align: [left, right, left, left, left, left]
tab-reading-parameters:
  caption: 'The parameters Table 2.2 does not give, in the two readings of the model (`data/model_readings.csv`):
    literal (the text as written) and updated (fitted to the thesis''s Adams results; fitted values are
    not thesis data).'
  columns:
  - [name, Parameter, code]
  - [description, What it is]
  - [unit, Unit]
  - [literal, Literal, .4g]
  - [updated, Updated, .4g]
  - [updated_status, 'Updated: status']
tab-model-variants:
  caption: The model's variants of what the thesis leaves implicit (the evidence for each is on the page
    on the model's variants and readings).
  columns:
  - [what, What]
  - [variant, The model]
tab-headline:
  caption: The initial design beside the thesis's Adams model, configurations 1 (90 degrees) and 4 (straight).
    Differences in % of the thesis's value, or in percentage points (pp) for the damping ratio.
  columns:
  - [configuration, Configuration, .0f]
  - [quantity_text, Quantity]
  - [thesis_text, Thesis]
  - [model_text, Model]
  - [difference_text, Difference]
  - [source, Thesis source]
  align: [right, left, right, right, right, left]
tab-listing:
  caption: 'The modes of configuration 1: Adams''s listing (section 2.2, by damped frequency) beside the
    model in both readings, paired by nearest eigenvalue; f undamped natural frequency, ζ damping ratio,
    Δ model minus Adams.'
  columns:  # the readings' columns follow (ch2_model.listing_table)
  - [mode_text, Adams mode]
  - [adams_frequency_hz, 'Adams: f (Hz)', 'defined .2f ']
  - [adams_damping_pct, 'Adams: ζ (%)', 'defined .1f ']
  wide: true
tab-table-4-12:
  caption: 'Table 4.12 reproduced: first natural frequency f1 and damping ratio ζ1 in the six configurations
    of Table 2.1 (axes in degrees), the thesis''s Adams model beside the model in the {reading} reading
    (Δ: model minus thesis) and, in the last two columns, in the {other_reading} reading.'
  columns:  # the other reading's columns follow where the frame has them (ch2_model.table_4_12_table)
  - [configuration, Nr., .0f]
  - [axes_text, 'Axes 1 and 2, 3 (°)']
  - [thesis_frequency_hz, Thesis f1 (Hz), .2f]
  - [model_frequency_hz, Model f1 (Hz), defined .3f]
  - [frequency_difference_pct, Δf1 (%), defined +.1f]
  - [thesis_damping_pct, Thesis ζ1 (%), .1f]
  - [model_damping_pct, Model ζ1 (%), defined .2f]
  - [damping_difference_pp, Δζ1 (pp), defined +.2f]
tab-settling-times:
  caption: 'The 2 % settling time of eq. 1.4.1 from the first mode of each configuration: on the thesis''s
    Table 4.12 values and on the model''s.'
  columns:
  - [configuration, Configuration, .0f]
  - [thesis_settling_time_s, Eq. 1.4.1 on Table 4.12 (s), .2f]
  - [model_settling_time_s, Model (s), defined .2f]
  - [settling_time_difference_pct, Difference (%), defined +.1f]
tab-ev-spring-frames:
  caption: Candidate frames of the joints' springs against Table 4.12 (largest first-frequency and damping
    differences over the six configurations) and the section 2.2 listing (RMS frequency difference of
    the 12 modes; largest difference of modes 10–12). Joint O acts in the ground frame.
  columns:
  - [joint_A, Joint A, frame_words]
  - [joint_B, Joint B, frame_words]
  - [joint_C, Joint C, frame_words]
  - [chosen, Chosen, chosen]
  wide: true
tab-ev-damping-unit:
  caption: First-mode damping ratio for the two variants of Table 2.2's damping unit.
  columns:
  - [damping_unit, Damping unit]
  - [configuration, Configuration, .0f]
  - [model_damping_pct, 'Model: ζ1 (%)', .2f]
  - [thesis_damping_pct, 'Thesis: ζ1 (%)', .1f]
  - [chosen, Chosen, chosen]
tab-ev-axis3:
  caption: Configurations 2, 3, 5 and 6 (axis 3 = ±20 degrees) of Table 4.12 for the sign of axis 3 and
    the Yoke's orientation.
  columns:
  - [axis3_positive, Positive axis 3]
  - [yoke, Yoke]
  - [chosen, Chosen, chosen]
  - [max_frequency_error_pct, Largest \|Δf1\| (%), defined .2f]
  - [max_damping_error_pp, Largest \|Δζ1\| (pp), defined .2f]
tab-ev-support-inertia:
  caption: The Support's principal inertia axes along the inclined link or along the ground axes.
  columns:
  - [support_inertia_axes, Support's inertia axes]
  - [chosen, Chosen, chosen]
  wide: true
tab-ev-support-length:
  caption: The Support's length as in section 4.1.1 or as printed in Table 2.2.
  columns:
  - [L2_m, L2 (m), .4f]
  - [chosen, Chosen, chosen]
  - [table_4_12_max_frequency_error_pct, 'Table 4.12: largest \|Δf1\| (%)', defined .2f]
  - [table_4_12_max_damping_error_pp, 'Table 4.12: largest \|Δζ1\| (pp)', defined .2f]
  - [static_deflection_config4_mm, 'Static deflection, configuration 4 (mm)', defined .3f]
tab-ev-mic-position:
  caption: 'Where the microscope''s mass sits: the static deflection of configuration 4 (Fz = −10 N) at
    the Yoke''s centre of mass, at D and at the microscope''s centre of mass, and the first natural frequencies,
    in the literal and updated readings, beside Tables 3.2 and 4.12.'
  columns:
  - [quantity, Quantity]
  - [literal, Literal, .3f]
  - [updated, Updated, .3f]
  - [thesis, Thesis, .2f]
  - [source, Thesis source]
tab-ev-velocity:
  caption: S (eq. 2.1.2) with the velocity component along the force and with the speed, configurations
    1 and 4, beside the thesis; last column the plain integral of |v| from 5 s to 20 s.
  columns:
  - [configuration, Configuration, .0f]
  - [velocity_measure, Velocity, velocity_words]
  - [model_s_mm, 'Model: S (mm)', .2f]
  - [thesis_s_mm, 'Thesis: S (mm)', .2f]
  - [difference_pct, Difference (%), +.1f]
  - [plain_integral_mm, Plain integral (mm), .2f]

