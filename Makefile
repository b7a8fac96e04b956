# Two entry points for a fresh machine (Python >= 3.11 and make):
#   make reproduce   the main job
#   make test        the test suite
# Each bootstraps .venv on first use.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test,sweep]"
	touch $(STAMP)

.PHONY: install test reproduce bench clean
install: $(STAMP)

# two pytest-xdist workers (the machines have 2 cores), one test file per worker at a time (module
# fixtures and caches stay in one process), one BLAS thread each
test: $(STAMP)
	OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 $(BIN)/python -m pytest -n 2 --dist loadfile

reproduce: $(STAMP)
	$(BIN)/netsus reproduce --quick --out out/reproduce
	@echo "open out/reproduce/report.html"

bench: $(STAMP)
	$(BIN)/python bench/run.py

clean:
	rm -rf $(VENV) .pytest_cache build src/*.egg-info
