# Table of contents of the book. Every notebook listed here is executed by papermill
# (microscope_support.book.build) before the book is built; the markdown pages are copied as
# they are. The introduction includes book/results.md ("Results at a glance"), which pastes
# the cells the chapters glue (microscope_support.book.glance).
format: jb-book
root: book/intro
parts:
  - caption: Reproduction of the thesis
    chapters:
      - file: notebooks/ch2_model
      - file: notebooks/ch3_validation
      - file: notebooks/ch4_design_studies
      - file: notebooks/ch5_tuned_mass_damper
      - file: book/conclusions
      - file: book/explorer
  - caption: About this reproduction
    chapters:
      - file: book/model-readings
      - file: book/errata
      - file: book/rerun
      - file: book/build-parameters
      - file: book/cite
      - file: book/api
        sections:
          - file: book/api-library
          - file: book/api-thesis
          - file: book/api-book
