# Everything runs inside .venv, created on first use from nothing but python3.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
DAY ?= examples/paper-day.json

.PHONY: run test bench clean

$(BIN)/timelines: pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(BIN)/timelines

run: $(BIN)/timelines
	$(BIN)/timelines plan $(DAY) -o plan.json --gantt plan.html
	$(BIN)/timelines simulate $(DAY) --plan plan.json --delays 5:0.3 --seed 1 \
	  --disturbance robot-failure:robot=C,at=10:30 -o trace.json --gantt trace.html

test: $(BIN)/timelines
	$(BIN)/python -m pytest

bench: $(BIN)/timelines
	$(BIN)/python benchmarks/stn.py
	$(BIN)/python benchmarks/engine.py
	$(BIN)/python benchmarks/day.py
	$(BIN)/python benchmarks/resolve.py
	$(BIN)/python benchmarks/dispatch.py
	$(BIN)/python benchmarks/execute.py
	$(BIN)/python benchmarks/replan.py
	$(BIN)/python benchmarks/startup.py

clean:
	rm -rf $(VENV) plan.json plan.html trace.json trace.html
