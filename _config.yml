# Jupyter Book 1 configuration. `make book` copies this file into a staging tree
# (_build/src) next to the papermill-executed chapter notebooks and builds from there;
# see microscope_support.book.build. Do not run `jupyter-book build .` here: the notebooks in
# notebooks/ are stored without outputs and are not executed by the book build.
title: "Vibration dissipation in a surgical microscope support system: an open reproduction"
author: The microscope-support reproduction team
copyright: "2026"  # the year of the commits the book is built from (the PDF is dated by the commit)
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

# The whole book as a PDF (`make pdf`, microscope_support.book.pdf): Sphinx's LaTeX builder
# with xelatex (the text has Unicode: pdflatex stops at the first Greek letter) and the
# FreeSerif font (Debian's fonts-freefont-otf); Jupyter Book's own LaTeX class would need
# bbm.sty from the 1.4 GB texlive-fonts-extra, so it is switched off.
latex:
  latex_engine: xelatex
  use_jupyterbook_latex: false
  latex_documents:
    targetname: book.tex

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
      - sphinx.ext.autodoc
      - sphinx.ext.napoleon
      - microscope_support.book.sphinx_api
      - microscope_support.book.sphinx_print
      # {stand-drawing}: the drawing of the stand in the introduction, made by the package
      - microscope_support.book.sphinx_figures
      # {glue:text} shows a value glued as 'not defined' in words under any number format.
      - microscope_support.book.glue
      # author-year labels in the list of references too (the text cites author-year)
      - microscope_support.book.citations
    numfig: true
    # Tables, figures and equations are numbered through the whole book ("Table 12"), in the
    # HTML and in the PDF (no reset per chapter, so the PDF's numbers are the HTML's).
    numfig_secnum_depth: 0
    math_numfig: true
    math_eqref_format: "Eq. ({number})"
    numfig_format:
      figure: "Figure %s"
      table: "Table %s"
      code-block: "Listing %s"
      section: "Section %s"
    bibtex_reference_style: author_year
    bibtex_default_style: authoryear
    # MathJax 3 is vendored by `make book` into _vendor/mathjax (npm pack mathjax@3),
    # copied to _static/mathjax in the built HTML: the book typesets maths offline.
    # book/_static/book.css: wide tables scroll in their own box, computed values in a quiet style.
    html_static_path:
      - _vendor
      - book/_static
    html_css_files:
      - book.css
    mathjax_path: mathjax/tex-mml-chtml.js
    html_show_sourcelink: false
    # Cell outputs of type text/markdown are parsed as MyST: book tables
    # (microscope_support.book.tables) become numbered, referable tables.
    nb_render_markdown_format: myst
    suppress_warnings: []
    # The API reference (book/api.md): numpy-style docstrings of the package's public API.
    # (microscope_support.book.sphinx_api escapes the docstrings' |x| and skips re-exports.)
    autodoc_member_order: bysource
    # the page's contents column lists the layers and modules, not every function
    toc_object_entries: false
    # signatures without the module (its heading names it); a long one gets a parameter a line
    add_module_names: false
    maximum_signature_line_length: 88
    autodoc_typehints: signature
    napoleon_google_docstring: false
    napoleon_numpy_docstring: true
    napoleon_use_param: false
    napoleon_use_rtype: false
    # The book is built offline, so there is no intersphinx inventory of numpy, pandas or
    # the standard library: type references to them in signatures cannot resolve.
    nitpick_ignore_regex:
      - ["py:(class|obj|data)", "(numpy|np|pandas|pd|scipy|sympy|sp|matplotlib|plt|pathlib|collections|typing|dataclasses|enum|os|concurrent|exudyn|SALib|dask|distributed|pyarrow|IPython|nbformat|yaml)(\\..*)?"]
      - ["py:(class|obj|data)", "(NodeNode|NotebookNode|Path|Callable|Sequence|Mapping|Iterable|Iterator|Any|Literal|Optional|Union|ArrayLike|NDArray|DataFrame|Series|Figure|Axes|Styler|Markdown|ndarray)"]
    # PDF: xelatex with FreeSerif (Unicode text: pi, zeta, minus signs, arrows); the book's
    # chapters carry the thesis's numbers in their titles ("4 Parametric analysis"), so
    # LaTeX does not number chapters and sections again; tables, figures and equations are
    # numbered through the book as in the HTML.
    latex_elements:
      papersize: a4paper
      pointsize: 10pt
      extraclassoptions: "openany,oneside"
      fontpkg: |
        \setmainfont{FreeSerif}
        \setsansfont{FreeSans}
        \setmonofont{FreeMono}[Scale=0.9]
      # (microscope_support.book.sphinx_print gives wide tables column widths; such
      # columns are set ragged-right, not justified)
      # Tables in 9 pt. A figure never taller than most of the page, so that its caption stays above the
      # footer (a tall grid of mode shapes ran off it); floats go where they fit ("htbp"),
      # not forced "here", which left half-empty pages before tall figures, and a figure of
      # up to 90 % of a page goes on a page with text, not alone on a float page (issue 17).
      preamble: |
        \setcounter{secnumdepth}{-2}
        \usepackage[export]{adjustbox}
        \renewcommand{\topfraction}{0.9}
        \renewcommand{\bottomfraction}{0.8}
        \renewcommand{\textfraction}{0.07}
        \renewcommand{\floatpagefraction}{0.8}
        \setcounter{topnumber}{3}
        \setcounter{totalnumber}{5}
        \makeatletter
        \g@addto@macro\sphinxattablestart{\small}
        \g@addto@macro\sphinxatlongtablestart{\small}
        \makeatother
        \renewcommand{\sphinxincludegraphics}[2][]{\includegraphics[max width=\linewidth,max totalheight=0.78\textheight,keepaspectratio,#1]{#2}}
        \makeatletter
        \newcolumntype{\X}[2]{>{\raggedright\arraybackslash}p{\dimexpr
          (\linewidth-\spx@arrayrulewidth)*#1/#2-\tw@\tabcolsep-\spx@arrayrulewidth\relax}}
        \makeatother
      # margins of 2 cm (Sphinx's default is 1 in): a wider text block, fewer pages
      sphinxsetup: "hmargin=2cm, vmargin={2cm,2.4cm}, TitleColor={rgb}{0,0,0}, InnerLinkColor={rgb}{0.1,0.3,0.45}, OuterLinkColor={rgb}{0.1,0.3,0.45}"
      figure_align: "htbp"
      printindex: ""
    latex_show_urls: footnote
    latex_show_pagerefs: false
    # No index pages (the PDF has bookmarks and the HTML a search): xelatex would make the
    # index with xindy, which Debian's TeX packages above do not include.
    latex_use_xindy: false
    latex_domain_indices: false
