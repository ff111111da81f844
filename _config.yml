# Jupyter Book 1 configuration. `make book` copies this file into a staging tree
# (_build/src) next to the papermill-executed chapter notebooks and builds from there;
# see microscope_support.book.build. Do not run `jupyter-book build .` here: the notebooks in
# notebooks/ are stored without outputs and are not executed by the book build.
title: "Vibration dissipation in a surgical microscope support system: an open reproduction"
author: The microscope-support reproduction team
copyright: "2025"
logo: ""

only_build_toc_files: true
exclude_patterns:
  - _build
  - .venv
  - _vendor
  - "**/.ipynb_checkpoints"
  - build
  - data
  - src
  - tests
  - scripts
  - benchmarks
  - examples
  - README.md

execute:
  # The notebooks are executed by papermill with the build parameters before the book
  # is built; the book build itself must never re-run them with their defaults.
  execute_notebooks: "off"

parse:
  myst_enable_extensions:
    - dollarmath
    - amsmath
    - colon_fence
    - deflist
    - substitution

bibtex_bibfiles:
  - book/references.bib

html:
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  use_multitoc_numbering: true
  home_page_in_navbar: true
  extra_footer: ""

launch_buttons:
  notebook_interface: classic
  binderhub_url: ""
  jupyterhub_url: ""
  thebe: false
  colab_url: ""

latex:
  use_jupyterbook_latex: false

sphinx:
  config:
    # Jupyter Book's default extensions without sphinx_thebe: thebe (live code from Binder)
    # needs the internet, and with Sphinx 7.4 its inline script is emitted twice per page,
    # a JavaScript error ("Identifier 'THEBE_JS_URL' has already been declared").
    # This list replaces Jupyter Book's, so it names bibtex and multitoc numbering too.
    extensions:
      - sphinx_togglebutton
      - sphinx_copybutton
      - myst_nb
      - jupyter_book
      - sphinx_comments
      - sphinx_external_toc
      - sphinx.ext.intersphinx
      - sphinx_design
      - sphinx_book_theme
      - sphinxcontrib.bibtex
      - sphinx_multitoc_numbering
    numfig: true
    math_numfig: true
    math_eqref_format: "Eq. ({number})"
    numfig_format:
      figure: "Figure %s"
      table: "Table %s"
      code-block: "Listing %s"
      section: "Section %s"
    bibtex_reference_style: author_year
    bibtex_default_style: plain
    # MathJax 3 is vendored by `make book` into _vendor/mathjax (npm pack mathjax@3),
    # copied to _static/mathjax in the built HTML: the book typesets maths offline.
    html_static_path:
      - _vendor
    mathjax_path: mathjax/tex-mml-chtml.js
    html_show_sourcelink: false
    # Cell outputs of type text/markdown are parsed as MyST: book tables
    # (microscope_support.book.tables) become numbered, referable tables.
    nb_render_markdown_format: myst
    suppress_warnings: []
