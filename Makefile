# Two commands set everything up on a fresh machine: `make test` and `make reproduce`.
# Each creates .venv and installs the project into it on first use; the install is redone
# only when pyproject.toml changes (the stamp file .venv/.installed records it).
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
OUT ?= results

.PHONY: test reproduce lint urdf clean bench

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

test: $(STAMP)
	$(PY) -m pytest

reproduce: $(STAMP)
	$(VENV)/bin/scara-pin reproduce --out $(OUT)

lint: $(STAMP)
	$(VENV)/bin/ruff check scara_pin tests benchmarks
	$(VENV)/bin/ruff format --check scara_pin tests benchmarks

# The quick benchmarks (a few minutes): the fast core's targets first, then the others.
bench: $(STAMP)
	$(PY) benchmarks/bench_core.py --quick
	$(PY) benchmarks/bench_regressor.py --number 500
	$(PY) benchmarks/bench_integrator.py
	$(PY) benchmarks/sweep_epsilon.py

urdf: $(STAMP)
	$(VENV)/bin/scara-pin urdf

clean:
	rm -rf $(VENV) $(OUT) .pytest_cache
