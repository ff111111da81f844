# The numbered tables of ch4_design_studies.ipynb (microscope_support.book.chapters.ch4_design_studies), as
# microscope_support.book.tables.declared_table reads them: per table name its caption, its
# columns ([frame column, header in words with unit, format]) and optionally wide and align.
# The chapter fills the {fields}; a format is a format spec, "defined SPEC [MISSING]" (a
# number or "not defined"), "code" (code font) or a name of the chapter module's formats.
tab-ch4-table-4-4:
  caption: &masks-caption 'The thesis''s {label} beside this model: the cells that keep the total mass and
    the position of point D. Each cell gives the thesis''s mark / the model''s (x: valid, –: not).'
  columns: []  # the rows' axis and a column per column of cells follow (ch4_design_studies.masks_table)
tab-ch4-table-4-5:
  caption: *masks-caption
  columns: []
tab-ch4-table-4-7:
  caption: *masks-caption
  columns: []
tab-ch4-trends:
  caption: 'The statements of section 4.1 on the trends beside the model, configuration 4: the trend of
    S as the variable rises (thesis and model), the range of S over the levels (of its mean), the trend
    of the settling time (eq. 1.4.1) and whether the model''s S agrees.'
  columns:
  - [variable, Variable, code]
  - [section, Section]
  - [thesis_statement, The thesis says]
  - [thesis_sign, 'S, thesis', sign]
  - [s_sign, 'S, model', sign]
  - [s_range_pct, Range of S (%), .2f]
  - [ts_sign, 'Settling time, model', sign]
  - [verdict, Model]
tab-ch4-practical-ranges:
  caption: The practical ranges of section 4.3 (`data/design_variables.csv`) of the study variables that
    have one; the masses and inertias have none.
  columns:
  - [name, Variable, code]
  - [group_words, Group]
  - [unit_words, Unit]
  - [value, Table 2.2, thesis_style]
  - [practical_min, Practical minimum, thesis_style]
  - [practical_max, Practical maximum, thesis_style]
  - [freedom, In the optimisation]
tab-ch4-combined-choices:
  caption: 'The combined improvement of section 4.4 reconstructed choice by choice: each change, its rule
    and the sentence of sections 4.1 and 4.3 it follows; every other variable keeps its value.'
  columns:
  - [variable, Variable, code]
  - [initial, Initial, thesis_style]
  - [new, New, thesis_style]
  - [rule, Rule]
  - [source, Section]
  - [quote, The thesis's words]
tab-ch4-table-4-14:
  caption: 'The thesis''s Table 4.14 beside the reconstructed combined design: first natural frequency
    f₁, its rise from Table 4.12 (thesis) and from the design (model), damping ratio ζ₁ and the settling
    time of eq. 1.4.1.'
  columns:
  - [configuration, Configuration, defined d –]
  - [thesis_f1_hz, f₁ thesis (Hz), .2f]
  - [f1_hz, f₁ model (Hz), .2f]
  - [thesis_f1_rise_pct, Rise thesis (%), +.1f]
  - [f1_rise_pct, Rise model (%), +.1f]
  - [thesis_zeta_pct, ζ₁ thesis (%), .1f]
  - [zeta_pct, ζ₁ model (%), .1f]
  - [thesis_settling_time_s, Settling time thesis (s), .2f]
  - [settling_time_s, Settling time model (s), .2f]
tab-ch4-subsets:
  caption: The {rows} subsets of the choices whose rises of the first frequency and of the damping ratio
    per configuration come closest to the thesis's rises from Table 4.12 to Table 4.14 (root mean square
    over the configurations; the Arm/Yoke split is one choice).
  columns:
  - [choices, Choices made]
  - [n_choices, Number, defined d –]
  - [mean_settling_time_s, Mean settling time (s), .2f]
  - [change_pct, Change (%), +.1f]
  - [rms_frequency_rise_difference_pct, 'RMS difference, rise of f₁ (%)', .2f]
  - [rms_damping_rise_difference_pp, 'RMS difference, rise of ζ₁ (pp)', .2f]
  - [rms_difference, RMS of both, .2f]
tab-ch4-optimum:
  caption: 'The optimum of the mean settling time and its bounds: at bound says whether the variable sits
    on its lower or upper bound; worth is how much the mean settling time rises if that variable alone
    goes back to its initial value; bound 10 % wider is how much it changes if that bound moves outward
    by 10 % of its value and the variable follows, the others at the optimum (a first-order answer: re-optimising
    can only do better), and whether that point still meets the constraints.'
  wide: true
  columns:
  - [name, Variable, code]
  - [initial, Initial, thesis_style]
  - [lower, Lower bound, thesis_style]
  - [upper, Upper bound, thesis_style]
  - [optimum, Optimum, thesis_style]
  - [change_pct, Change (%), +.1f]
  - [at_bound, At bound]
  - [revert_change_s, Worth (s), .3f]
  - [relaxed_change_s, Bound 10 % wider (s), +.3f]
  - [relaxed_ok, Then feasible]
tab-ch4-optimum-constraints:
  caption: 'The constraints at the optimum: total mass (eq. 2.1.3), static deflection per configuration
    (robustness, section 1.4) and the position of point D (eqs. 2.1.4-2.1.5). Free variables says whether
    a free variable can change the constraint at all.'
  columns:
  - [constraint, Constraint]
  - [value, At the optimum, .4g]
  - [limit, Limit, .4g]
  - [kind_words, Kind]
  - [slack, Slack, .3g]
  - [changeable, Free variables]
  - [state, State]
tab-ch4-optimisation-variants:
  caption: 'Which constraint limits what: the optimisation with other ranges and scenarios.'
  columns:
  - [variant, Variant]
  - [change_pct, Change of the mean settling time (%), +.1f]
  - [constraints, Active constraints]
tab-ch4-sobol-practical:
  caption: 'Mean settling time: total Sobol indices (95 % intervals) when only the variables section 4.3
    lets change vary, over its practical ranges (the optimisation''s box; the lengths it fixes and the
    microscope mass stay at the design''s values), beside their rank and index over the chapter 4 ranges.'
  columns:
  - [rank, Rank, defined d –]
  - [variable, Variable, code]
  - [range_text, Practical range (SI)]
  - [st_text, Total $S_T$]
  - [study_rank, Rank over the chapter 4 ranges, defined d –]
  - [study_st, $S_T$ over the chapter 4 ranges, .3f]

tab-ch4-sobol-settling:
  caption: &sobol-caption '{measure_words}: the {rows} largest total Sobol indices (95 % intervals) beside the one-at-a-time
    ranking (the range of the measure over each variable''s levels). Interval against the next says whether
    the intervals put this variable and the next in this order.'
  columns: &sobol-columns
  - [sobol_rank, Rank, defined d –]
  - [variable, Variable, code]
  - [group_words, Group]
  - [s1_text, First order $S_1$]
  - [st_text, Total $S_T$]
  - [interaction, '$S_T - S_1$', .3f]
  - [separated, Interval against the next]
  - [oat_rank, One-at-a-time rank, defined d –]
  - ['oat_range_{oat_measure}', 'One-at-a-time range ({oat_unit})', .3g]
tab-ch4-sobol-s:  # the same table of S
  caption: *sobol-caption
  columns: *sobol-columns
# The tables of the identification of Table 4.14: the frames of thesis.table_4_14 are in words
# already, shown under their own column names (no columns declared).
tab-ch4-identification-changes:
  caption: The changes section 4.3 allows, in the directions it allows, and their round steps (the identification
    of Table 4.14).
  wide: true
tab-ch4-identification-svd:
  caption: Singular values and leading changes of the scaled sensitivity matrix at the least-squares optimum,
    each change in its round step; the standard deviation along each direction is that of the rounding
    of Tables 4.12 and 4.14 alone.
  wide: true
tab-ch4-identification-path:
  caption: 'The least-squares fit, the best round designs with at most one, two, three changes and the
    best with up to four that leaves the Arm unchanged: misfit (sum of squared residuals, printed digits),
    largest residual and the change of the mean settling time from the initial design.'
  wide: true
tab-ch4-identification-reproduction:
  caption: 'Table 4.14 (thesis) beside the identified design: first natural frequency and damping ratio,
    their difference from Table 4.14 and the difference of their rise from Table 4.12 (model minus thesis),
    and the settling time of eq. 1.4.1.'
  wide: true
tab-ch4-identification-recommendations:
  caption: The recommendations of sections 4.1-4.3 (the reconstruction's values) beside the identified
    design, and the misfit when each is forced and the other changes refitted.
  wide: true
tab-ch4-identification-profiles:
  caption: 'Misfit profiles: the round values of each change that stay inside the 95 % region of the least-squares
    fit when the other changes are refitted.'
tab-ch4-identification-readings:
  caption: 'The identified design in the two readings (a dash: unchanged); identified by this book from
    Table 4.14, not thesis values (`data/designs/table_4_14_identified.csv`).'
