# caudal: make setup | make test | make run
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.setup.stamp

.PHONY: setup test test-fast run reproduce bench lint docs api validation numbers clean

setup: $(STAMP)

# re-installs only when pyproject.toml changes (or the venv is new)
$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet -e '.[test]'
	$(BIN)/python -m caudal.warmup
	touch $@

# the kernels are compiled once before the parallel run, so that every test process loads the
# same cached machine code (see caudal/warmup.py)
test: setup
	$(BIN)/ruff check caudal tests
	$(BIN)/mypy
	$(BIN)/python -m caudal.warmup
	$(BIN)/python -m pytest -n 2 --dist worksteal

test-fast: setup
	$(BIN)/python -m caudal.warmup
	$(BIN)/python -m pytest -m "not slow"

run: setup
	$(BIN)/caudal run --out results/default

reproduce: setup
	$(BIN)/caudal reproduce --out results/paper

# speed figures of docs/performance.md (a few minutes; not a test)
bench: setup
	mkdir -p results
	$(BIN)/caudal bench --json results/bench.json

lint: setup
	$(BIN)/ruff check caudal tests
	$(BIN)/mypy

# regenerate the key tables of docs/case-file.md and docs/energy.md from the schemas (caudal/config)
docs: setup
	$(BIN)/python -c "from caudal.pages.schema import write_docs; write_docs()"

# regenerate docs/api.md from the docstrings of the Python API
api: setup
	$(BIN)/python -m caudal.pages.api docs/api.md

# regenerate docs/validation.md from the validation functions (about two minutes)
validation: setup
	$(BIN)/python -m caudal.pages.validation docs/validation.md
	$(BIN)/python -m caudal.pages.numbers

# copy the figures of the last `make reproduce` and `make bench` into docs/numbers.json and write
# the README's "Numbers" section from it
numbers: setup
	$(BIN)/python -m caudal.pages.numbers --study results/paper/numbers.json --bench results/bench.json

clean:
	rm -rf results build *.egg-info caudal.egg-info .pytest_cache .mypy_cache .ruff_cache .hypothesis
	find . -path ./$(VENV) -prune -o -name __pycache__ -type d -exec rm -rf {} +
