# A study of a heavier microscope (all modules mounted: 12 kg instead of 10 kg, thesis
# sections 4.3 and 5.2) on a joint A twice as stiff about y.
# Build the book with it:   make book PARAMS=examples/heavy-microscope.yaml
# Check it without building: microscope-support check-params examples/heavy-microscope.yaml
# Design variables: names, units and ranges with `microscope-support variables`
# (data/design_variables.csv).
design:
  Mmic: 12.0     # kg, microscope mass: the top of its practical range (9..12 kg, section 4.3)
  # N*m/rad, torsional stiffness of joint A about y (thesis: 5.55e4). On purpose above the
  # practical range of data/design_variables.csv (5.55e4..6.66e4): section 4.3 says the
  # stiffness of joints O and A "may be increased" and gives no upper number; the 6.66e4 is
  # a reading (the chapter 4 study maximum). The build warns about it and lists it on the
  # page "Parameters of this build"; the model is valid for it (a stiffer joint, smaller
  # deflections).
  TAy: 1.1e5

# Chapter parameters, by notebook (the names and ranges: microscope-support chapter
# --list-params ch2, or the table of book/rerun.md); `all:` sets a parameter in every
# notebook that declares it.
notebooks:
  ch2_model:
    configurations: [1, 4]
