# Two entry points; each creates .venv if missing and installs what it needs.
#   make demo  -- a short MBPO run with world model reset on InvertedPendulum-v5
#   make test  -- ruff, mypy (pyproject.toml's [tool.mypy]) + the test suite (without `slow` tests)
PY ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test test-slow bench lint clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	# CPU wheel of torch first, so nothing pulls a multi-GB CUDA build.
	$(BIN)/python -m pip install -q "torch==2.13.0"
	$(BIN)/python -m pip install -q -e ".[dev,dmc,atari]"
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/primacy train mbpo env=InvertedPendulum-v5 overlay=ci reset.target=model run.progress=true run.checkpoint_every=1000 run.dir=runs/demo-$$(date +%Y%m%d-%H%M%S)

# The suite runs on every core (pytest-xdist; one torch thread per worker, tests/conftest.py).
test: $(STAMP)
	$(BIN)/ruff check primacy tests benchmarks
	$(BIN)/mypy
	$(BIN)/python -m pytest -q -n auto --dist worksteal

test-slow: $(STAMP)
	$(BIN)/python -m pytest -q -n auto --dist worksteal -m slow

bench: $(STAMP)
	$(BIN)/primacy bench

lint: $(STAMP)
	$(BIN)/ruff check primacy tests benchmarks
	$(BIN)/mypy

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache
