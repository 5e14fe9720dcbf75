# Two commands set everything up on a fresh machine: `make test` and `make reproduce`.
# Each creates .venv and installs the project with its extras into it on first use; the install
# is redone only when pyproject.toml changes (the stamp file .venv/.installed records it).
# `make test` also installs headless Chromium for the browser tests (tools/ensure_browser.sh:
# Debian's chromium and chromium-driver through apt-get as root; otherwise it stops, naming them).
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
OUT ?= results

.PHONY: test test-exhaustive test-all fuzz reproduce lint urdf clean bench

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

# The suite on TEST_JOBS processes (pytest-xdist); tests/conftest.py keeps each module's
# module-scoped fixtures on one of them and puts the longest modules first.
TEST_JOBS ?= 2

test: $(STAMP)
	bash tools/ensure_browser.sh
	$(PY) -m pytest -n $(TEST_JOBS) --dist loadgroup

# The exhaustive tier alone (marked `exhaustive`: repetition of what `make test` checks, never a
# check of its own); `make test-all` runs both. pytest's exit 5 is "no test selected".
test-exhaustive: $(STAMP)
	bash tools/ensure_browser.sh
	$(PY) -m pytest -n $(TEST_JOBS) --dist loadgroup -m exhaustive || test $$? -eq 5

test-all: test test-exhaustive

# The hostile-input harness at length (issue 25, item 7): the fuzz tests with
# SCARA_PIN_FUZZ_EXAMPLES examples for the standard one (200 in `make test`; tests/fuzzing.py
# scales the others), derandomised, under two minutes on a shared 2-core machine.
FUZZ_EXAMPLES ?= 600
FUZZ_TESTS := tests/test_fuzz_api.py tests/test_cli_fuzz.py tests/test_urdf_fuzz.py tests/test_corpus.py
fuzz: $(STAMP)
	SCARA_PIN_FUZZ_EXAMPLES=$(FUZZ_EXAMPLES) $(PY) -m pytest -q -n $(TEST_JOBS) --dist loadgroup $(FUZZ_TESTS)

reproduce: $(STAMP)
	$(VENV)/bin/scara-pin reproduce --out $(OUT)

# ruff: pyflakes, pycodestyle, imports, bugbear, pyupgrade, numpy, and the public API's docstrings
# (pydocstyle, Google convention) and annotations (pyproject.toml, [tool.ruff]).
lint: $(STAMP)
	$(VENV)/bin/ruff check scara_pin tests benchmarks tools notebooks docs/conf.py
	$(VENV)/bin/ruff format --check scara_pin tests benchmarks tools

# The quick benchmarks (a few minutes): the fast core's targets first, then the others.
bench: $(STAMP)
	$(PY) benchmarks/bench_core.py --quick
	$(PY) benchmarks/bench_regressor.py --number 500
	$(PY) benchmarks/bench_integrator.py
	$(PY) benchmarks/bench_urdf.py
	$(PY) benchmarks/sweep_epsilon.py
	$(PY) benchmarks/compare_implicit.py
	$(PY) benchmarks/compare_adaptive.py
	$(PY) benchmarks/bench_laws.py --quick
	$(PY) benchmarks/bench_batched.py --quick
	$(PY) benchmarks/bench_study.py --quick --figure $(OUT)/robustness_growth.png

urdf: $(STAMP)
	$(VENV)/bin/scara-pin urdf

clean:
	rm -rf $(VENV) $(OUT) .pytest_cache

# The site (docs/: the guide, the notebooks, the API reference; docs/conf.py), warnings as
# errors, into build/docs/. A notebook is rendered from its executed copy in build/notebooks/
# (written by `make test`) when that is current, else executed here. The doc tools are the
# `docs` extra, part of `test`. One process: with -j, Sphinx 9.0's viewcode links the source
# pages to anchors on the wrong API pages (tests/test_site.py found eleven).
DOCS_OUT := build/docs

.PHONY: docs
docs: $(STAMP)
	rm -rf $(DOCS_OUT) build/jupyter_execute
	$(PY) -m sphinx -W --keep-going -b html docs $(DOCS_OUT)
