# One-command set-up: `make test` and `make book` create .venv from environment.txt when needed.
#   make book                      build the whole book into _build/html (defaults of the thesis);
#                                  re-executes only the chapters whose inputs changed
#   make book PARAMS=study.yaml    build it with other parameters (see book/rerun.md)
#   make test                      run the test suite on two cores (includes a small book build), after make lint
#   make lint                      ruff (lint and format check) and mypy (pyproject.toml)
#   make wheel                     build the installable package into dist/
#   make pdf                       the whole book as one PDF (after make book; installs TeX with apt)
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
PARAMS ?=
PARAMS_ARG := $(if $(PARAMS),--params $(PARAMS))

# MathJax 3 is vendored at install time so that the built book typesets maths offline.
MATHJAX_VERSION := 3.2.2
MATHJAX := _vendor/mathjax/tex-mml-chtml.js

# ml-matrix for the design explorer (book/explorer.md), from the committed lock file.
EXPLORER_VENDOR := explorer/node_modules/ml-matrix/matrix.umd.js

.PHONY: test lint book clean mathjax wheel pdf tex explorer-vendor

$(STAMP): environment.txt pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install --quiet --upgrade pip
	$(VENV)/bin/pip install --quiet -r environment.txt
	$(PY) -m ipykernel install --sys-prefix --name python3 >/dev/null
	touch $(STAMP)

$(MATHJAX):
	rm -rf _vendor/mathjax _vendor/.mathjax-pack
	mkdir -p _vendor/.mathjax-pack
	cd _vendor/.mathjax-pack && npm pack --silent mathjax@$(MATHJAX_VERSION) >/dev/null
	tar -xzf _vendor/.mathjax-pack/mathjax-$(MATHJAX_VERSION).tgz -C _vendor/.mathjax-pack
	mv _vendor/.mathjax-pack/package/es5 _vendor/mathjax
	cp _vendor/.mathjax-pack/package/LICENSE _vendor/mathjax/LICENSE
	rm -rf _vendor/.mathjax-pack
	test -f $(MATHJAX)

mathjax: $(MATHJAX)

$(EXPLORER_VENDOR): explorer/package.json explorer/package-lock.json
	cd explorer && npm ci --silent --no-audit --no-fund
	test -f $(EXPLORER_VENDOR) && touch $(EXPLORER_VENDOR)

explorer-vendor: $(EXPLORER_VENDOR)

# The PARAMS file is validated before anything else (before MathJax is vendored with npm).
book: $(STAMP)
	$(PY) -m microscope_support.book.build --check-only $(PARAMS_ARG)
	$(MAKE) --no-print-directory mathjax explorer-vendor
	$(PY) -m microscope_support.book.build $(PARAMS_ARG)

# Debian's TeX for the PDF (xelatex, latexmk, FreeSerif) and poppler for its checks; about 470 MB.
TEX_PACKAGES := texlive-latex-recommended texlive-latex-extra texlive-fonts-recommended texlive-xetex latexmk fonts-freefont-otf poppler-utils

tex:
	@command -v xelatex >/dev/null && command -v latexmk >/dev/null && command -v pdftotext >/dev/null \
	  || { DEBIAN_FRONTEND=noninteractive apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $(TEX_PACKAGES) >/dev/null; }

# The PDF typesets the tree that `make book` executed (nothing runs again).
pdf: book tex
	$(PY) -m microscope_support.book.pdf

wheel: $(STAMP)
	$(VENV)/bin/pip wheel --quiet --no-deps --no-build-isolation -w dist .

# Lint first: ruff (lint, then the format check) and mypy, configured in pyproject.toml.
lint: $(STAMP)
	$(VENV)/bin/ruff check src tests benchmarks
	$(VENV)/bin/ruff format --check src tests benchmarks
	$(VENV)/bin/mypy

# Two pytest-xdist workers (the two cores); a module's tests stay on one worker and the tests
# that read the session's small book share one (tests/conftest.py), so nothing is built twice.
# One BLAS thread per worker: the tests' matrices are small, and extra threads only spin.
TEST_WORKERS ?= 2

test: lint $(STAMP) $(MATHJAX) $(EXPLORER_VENDOR)
	OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 $(PY) -m pytest -q -n $(TEST_WORKERS) --dist loadscope

clean:
	rm -rf _build build dist
