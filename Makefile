# The two set-up commands of the README: `make run` (install, then the pipeline) and
# `make test` (install, then the test suite). Both build the virtual environment $(VENV).
VENV ?= .venv
BIN := $(VENV)/bin
PYTHON ?= python3

.PHONY: run test install lint

$(BIN)/.oodil-installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[test,ray,minari]'
	touch $@

install: $(BIN)/.oodil-installed

run: install
	PATH="$(abspath $(BIN)):$$PATH" dvc repro
	PATH="$(abspath $(BIN)):$$PATH" oodil verdict

# two pytest workers (the machine's cores), a test file on one of them (its fixtures built once)
test: install
	PATH="$(abspath $(BIN)):$$PATH" python -m pytest -q -n 2 --dist loadfile

lint: install
	$(BIN)/ruff check .
