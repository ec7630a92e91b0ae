# make demo / make test / make bench: each creates .venv when missing and installs the project.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
DEMO_STAMP := $(VENV)/.installed-plots
TEST_STAMP := $(VENV)/.installed-rllib

.PHONY: demo test bench lint graph docs clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip

$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/pip install --quiet -e '.[dev]'
	touch $(STAMP)

# The demo needs only the simulator and matplotlib, not the test, training and docs tools.
$(DEMO_STAMP): $(BIN)/python pyproject.toml
	$(BIN)/pip install --quiet -e '.[plots]'
	touch $(DEMO_STAMP)

# The tests also need Ray RLlib, so that its training test runs rather than skips.
$(TEST_STAMP): $(STAMP)
	$(BIN)/pip install --quiet -e '.[dev,rllib]'
	touch $(TEST_STAMP)

# The quick reproduction: every chapter at 2 seeds, runs capped at 1200 s, and the report.
demo: $(DEMO_STAMP)
	SDL_VIDEODRIVER=dummy $(BIN)/swarm-env reproduce --quick --out results

test: $(TEST_STAMP)
	$(BIN)/ruff check .
	$(BIN)/python -m pytest -q -m "not slow"; status=$$?; \
	if [ $$status -eq 5 ]; then echo "pytest collected no tests" >&2; exit 1; fi; exit $$status

bench: $(STAMP)
	$(BIN)/pip install --quiet -e '.[dev,bench]'
	$(BIN)/python bench/bench_step.py
	$(BIN)/python bench/step_breakdown.py
	$(BIN)/python bench/bench_learning.py
	$(BIN)/python bench/false_announcements.py --hours 10
	$(BIN)/python bench/forager_pushes.py

lint: $(STAMP)
	$(BIN)/ruff check .

# The documentation site, with the API reference from the docstrings, into site/ (warnings are errors).
docs: $(STAMP)
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict

# The import graph by layer; fails on a loop or an upward import.
graph: $(BIN)/python
	$(BIN)/python .ci/import_graph.py

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache site
