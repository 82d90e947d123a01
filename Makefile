# gam compendium pipeline. `make help` lists the targets.
#   make all   — create .venv if needed, execute every notebook with papermill, collate the ledger
#   make test  — create .venv if needed, run pytest (which also executes every notebook)
SHELL := /bin/bash
.DEFAULT_GOAL := all
.DELETE_ON_ERROR:

PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.gam-installed

NOTEBOOKS := $(sort $(wildcard notebooks/[0-9][0-9]_*.ipynb))
EXECUTED  := $(patsubst notebooks/%,results/notebooks/%,$(NOTEBOOKS))
GAM_SRC   := $(shell find gam -name '*.py' -not -path '*/__pycache__/*')
DATA      := $(shell find data -type f -not -name '*.md')

# Reproducibility of figures and hashes; no display needed.
export MPLBACKEND := Agg
export SOURCE_DATE_EPOCH := 0
export PYTHONHASHSEED := 0
export PYDEVD_DISABLE_FILE_VALIDATION := 1

.PHONY: all test help clean distclean venv benchmarks notebooks ledger

all: notebooks ledger ## regenerate every figure, table and the ledger

notebooks: $(EXECUTED)

ledger: results/ledger.csv

help: ## list the targets
	@grep -E '^[a-z][a-zA-Z_-]*:.*## ' $(MAKEFILE_LIST) | sed -E 's/:.*## /\t/' | expand -t 14
	@echo "one notebook:  make results/notebooks/NN_name.ipynb"
	@echo "notebooks:     $(notdir $(NOTEBOOKS))"

venv: $(STAMP) ## create .venv from environment.txt and install gam into it

$(STAMP): environment.txt pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --no-deps -r environment.txt
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --no-deps -e .
	@touch $@

# One rule for every notebook: papermill runs it top to bottom from notebooks/ with its
# default parameters; a failing cell stops make, papermill prints the cell's error, and
# .DELETE_ON_ERROR removes the half-executed output.
results/notebooks/%.ipynb: notebooks/%.ipynb $(STAMP) $(GAM_SRC) $(DATA)
	@mkdir -p $(@D)
	@echo "papermill $< -> $@"
	@$(BIN)/papermill --cwd notebooks --kernel python3 --no-progress-bar --log-level WARNING $< $@

results/ledger.csv results/ledger.md &: $(EXECUTED)
	$(BIN)/python -m gam ledger collate results

test: $(STAMP) ## run the tests (executes every notebook through papermill)
	$(BIN)/python -m pytest

benchmarks: $(STAMP) ## run the benchmark scripts (figures quoted in README.md)
	@for b in benchmarks/bench_*.py; do echo "== $$b"; $(BIN)/python $$b || exit 1; done

clean: ## remove executed notebooks and figures (committed tables and ledger stay)
	rm -rf results/notebooks results/figures

distclean: clean ## also remove the virtual environment
	rm -rf $(VENV) *.egg-info
