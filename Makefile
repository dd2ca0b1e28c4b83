# Everything runs inside .venv, created on first use from nothing but python3.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
SCENARIO ?= ../shared/scenarios/paper-day.json
EXAMPLE_DAY := $(if $(wildcard $(SCENARIO)),$(SCENARIO),examples/paper-day.json)

.PHONY: run test bench clean

$(BIN)/activate: pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	touch $(BIN)/activate

run: $(BIN)/activate
	$(BIN)/timelines plan $(EXAMPLE_DAY) -o plan.json --gantt plan.html

test: $(BIN)/activate
	$(BIN)/python -m pytest

bench: $(BIN)/activate
	$(BIN)/python benchmarks/stn.py

clean:
	rm -rf $(VENV) plan.json plan.html
