# gam compendium pipeline. `make help` lists the targets.
#   make all   — create .venv if needed, execute every notebook with papermill, collate the
#                ledger, build the HTML book (results/book/index.html) and its PDF
#   make check — the fast tier: lint (ruff), types (mypy), import contracts, the unit tests
#                that execute no notebook and build no book (both cores)
#   make test  — create .venv if needed, the static checks, then every test on both cores
#                (which also executes every notebook and builds the book)
SHELL := /bin/bash
.DEFAULT_GOAL := all
.DELETE_ON_ERROR:

PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.gam-installed

NOTEBOOKS := $(sort $(wildcard notebooks/[0-9][0-9]_*.ipynb))
STEMS     := $(basename $(notdir $(NOTEBOOKS)))
EXECUTED  := $(patsubst notebooks/%,results/notebooks/%,$(NOTEBOOKS))
GAM_SRC   := $(shell find gam -name '*.py' -not -path '*/__pycache__/*')
BOOK_SRC  := $(shell find book -type f -not -path '*/__pycache__/*')
# The READMEs the book's data-format pages include (every README under data/).
DATA_DOCS := $(shell find data -name README.md)

# What each notebook reads from data/ (files or directories). A notebook missing from this
# table depends on all of data/, so a new notebook is always correct, if rerun too often.
DATA_01_workspace_wrench_matrix := data/grasps data/thesis_values
DATA_02_grasp_wrench_space      := data/grasps data/thesis_values
DATA_03_plate_shear             := data/grasps data/thesis_values
DATA_04_pull_tests              := data/trials/pull.csv data/grasps data/thesis_values
DATA_05_placement               := data/trials/placement.csv data/thesis_values
DATA_06_machine_emulator        := data/gcode data/machines data/grasps data/trials/placement.csv data/thesis_values
DATA_08_robustness              := data/grasps data/uncertainty data/design data/machines
data_files = $(shell find $(or $(DATA_$(1)),data) -type f -not -name '*.md')

# Reproducibility of figures and hashes; no display needed.
export MPLBACKEND := Agg
export SOURCE_DATE_EPOCH := 0
export PYTHONHASHSEED := 0
export PYDEVD_DISABLE_FILE_VALIDATION := 1
# The kernels show tables in full, not cut to pandas' interactive limits (what the book shows).
export IPYTHONDIR := $(CURDIR)/mk/ipython
# Byte-compiled modules are kept (in the ignored __pycache__ folders), even where the shell says
# not to write them: a test run starts some hundred Python processes (notebook kernels, `gam`
# commands, Dask workers), and each would compile gam's 22,000 lines again, each test worker the
# tests with pytest's rewritten asserts (half of its collection: 8.1 s of CPU -> 4.5 s).
unexport PYTHONDONTWRITEBYTECODE

.PHONY: all test check lint types contracts help clean distclean venv benchmarks notebooks ledger book book-pdf

all: notebooks ledger book-pdf ## regenerate every figure, table, the ledger, then the book and its PDF

# The fast tier first in `make help`: what to run before every commit.
check: lint types contracts $(STAMP) ## lint, types, import contracts and the unit tests (no notebook, no book, nothing marked slow), ~40 s
	$(BIN)/python -m pytest -q -n 2 --dist loadscope --no-loadscope-reorder -m "not notebooks and not book and not slow"

lint: $(STAMP) ## ruff (pyflakes, pycodestyle, bugbear, numpydoc rules; config in pyproject.toml)
	$(BIN)/ruff check gam tests benchmarks mk book

types: $(STAMP) ## mypy on gam/ (config in pyproject.toml)
	$(BIN)/mypy

contracts: $(STAMP) ## the package layers (import-linter; contracts in pyproject.toml)
	$(BIN)/lint-imports --no-cache

notebooks: $(EXECUTED)

ledger: results/ledger.csv

book: results/book/index.html ## build the HTML book from results/notebooks (no re-execution)

book-pdf: results/book/downloads/gam-book.pdf ## the book and one PDF of it (headless Chromium, no TeX)

help: ## list the targets
	@grep -hE '^[a-z][a-zA-Z_-]*:.*## ' $(firstword $(MAKEFILE_LIST)) mk/mutants.mk | sed -E 's/:.*## /\t/' | expand -t 14
	@echo "one notebook:  make results/notebooks/NN_name.ipynb"
	@echo "notebooks:     $(notdir $(NOTEBOOKS))"

venv: $(STAMP) ## create .venv from environment.txt and install gam into it

$(STAMP): environment.txt pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --no-deps -r environment.txt
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --no-deps -e .
	@echo "compiling gam's numba kernels into __pycache__ (once, about a minute)"
	$(BIN)/python -m gam.jit
	@touch $@

# Each notebook depends on the gam sources it imports (transitively, read from the code by
# mk/nbdeps.py) — regenerated when a notebook or a gam source changes.
build/notebook-deps.mk: mk/nbdeps.py $(NOTEBOOKS) $(GAM_SRC)
	@mkdir -p $(@D)
	@$(PYTHON) mk/nbdeps.py $(NOTEBOOKS) > $@
-include build/notebook-deps.mk
-include mk/mutants.mk

# ... and on the data it reads (table above).
$(foreach s,$(STEMS),$(eval results/notebooks/$(s).ipynb: $(call data_files,$(s))))

# Every run lists the files it wrote in results/notebooks/NN.outputs; an executed notebook
# depends on them, and a missing one (deleted figure or table) has an empty rule, so the
# notebook that wrote it reruns.
outputs_of = $(if $(wildcard results/notebooks/$(1).outputs),$(strip $(file < results/notebooks/$(1).outputs)))
$(foreach s,$(STEMS),$(eval results/notebooks/$(s).ipynb: $(call outputs_of,$(s))))
OUTPUTS := $(sort $(foreach s,$(STEMS),$(call outputs_of,$(s))))
$(if $(OUTPUTS),$(eval $(OUTPUTS): ;))

# One rule for every notebook: papermill runs it top to bottom from notebooks/ with its
# default parameters; a failing cell stops make, papermill prints the cell's error, and
# .DELETE_ON_ERROR removes the half-executed output.
results/notebooks/%.ipynb: notebooks/%.ipynb $(STAMP)
	@mkdir -p $(@D) results/figures results/tables results/ledger
	@touch results/notebooks/.$*.started
	@echo "papermill $< -> $@"
	@$(BIN)/papermill --cwd notebooks --kernel python3 --no-progress-bar --log-level WARNING $< $@
	@find results/figures results/tables results/ledger -type f -newer results/notebooks/.$*.started \
	  | sort > results/notebooks/$*.outputs
	@rm -f results/notebooks/.$*.started
	@touch $@

results/ledger.csv results/ledger.md &: $(EXECUTED)
	$(BIN)/python -m gam ledger collate results

results/book/index.html: $(EXECUTED) results/ledger.csv $(BOOK_SRC) $(DATA_DOCS) $(STAMP)
	@echo "book -> results/book/index.html"
	@$(BIN)/python book/build.py --results results --out results/book --stage build/book-src
	@touch $@

# The same build, then every page printed in reading order to one PDF (contents, page numbers,
# an outline); the front page links it.
results/book/downloads/gam-book.pdf: $(EXECUTED) results/ledger.csv $(BOOK_SRC) $(DATA_DOCS) $(STAMP)
	@echo "book and its PDF -> results/book/index.html, $@"
	@$(BIN)/python book/build.py --results results --out results/book --stage build/book-src --pdf
	@touch results/book/index.html $@

test: lint types contracts $(STAMP) ## everything CI runs: static checks, then all tests on both cores (notebooks, book in Chromium)
	$(BIN)/python -m pytest -n 2 --dist loadscope --no-loadscope-reorder

benchmarks: $(STAMP) ## run the benchmark scripts (figures quoted in README.md)
	@for b in benchmarks/bench_*.py; do echo "== $$b"; $(BIN)/python $$b || exit 1; done
	@for a in --listing --linf; do echo "== benchmarks/bench_gws.py $$a"; \
	    $(BIN)/python benchmarks/bench_gws.py $$a || exit 1; done

clean: ## remove executed notebooks, figures and the book (committed tables and ledger stay)
	rm -rf results/notebooks results/figures results/book build

distclean: clean ## also remove the virtual environment
	rm -rf $(VENV) *.egg-info
