# fluidnav: `make demo` runs the default scenario, `make test` runs every check,
# `make bench` the speed figures, `make wheel` a wheel with the kernels compiled ahead.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test bench wheel lint clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev,viz,pandas,ros2,gym,currents,baselines,dist]'
	# byte-compiled once here: where PYTHONDONTWRITEBYTECODE is set, Python would otherwise
	# compile every module of the editable install again at each start (0.2-0.3 s a command)
	$(BIN)/python -m compileall -q src/fluidnav > /dev/null
	$(BIN)/fluidnav compile
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/fluidnav demo

test: $(STAMP)
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/mypy
	$(BIN)/python -m pytest -v -p no:cacheprovider --durations=10

bench: $(STAMP)
	$(BIN)/python benchmarks/run_all.py

wheel: $(STAMP)
	$(BIN)/python scripts/build_wheel.py

clean:
	rm -rf $(VENV) out build dist *.egg-info src/*.egg-info
