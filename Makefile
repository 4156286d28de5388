# Two commands do all set-up on a fresh machine:
#   make demo   - create .venv, install, run the pick demo
#   make test   - create .venv, install, run the whole test suite (what CI runs)
PYTHON ?= python3
VENV   ?= .venv
BIN     = $(VENV)/bin
STAMP   = $(VENV)/.installed-stamp

.PHONY: demo test lint chromium bench bench-cycle bench-detector bench-perception bench-scaling bench-start bench-heldout install clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	@# An editable install leaves compiling to the first import, which PYTHONDONTWRITEBYTECODE
	@# turns off: every start would compile the package again (0.15 s).
	$(BIN)/python -m compileall -q pipeline tools
	touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	$(BIN)/pickdemo run

test: lint chromium
	$(BIN)/python -m pytest -n 2 --dist loadgroup -q

# The report's browser test drives Debian's Chromium (Playwright cannot download its own browser here).
chromium:
	@command -v chromium >/dev/null || { apt-get update -qq && apt-get install -y -qq chromium >/dev/null; }

lint: $(STAMP)
	$(BIN)/ruff check pipeline tests tools
	$(BIN)/ruff format --check pipeline tests tools
	$(BIN)/mypy

bench-detector: $(STAMP)
	$(BIN)/python -m tools.detector_benchmark

# Perception of one frame: exact vs a fused D435 capture, side by side (one core).
bench-perception: $(STAMP)
	$(BIN)/python -m tools.perception_bench

# Cost of a cycle on one core; COMPARE=<commit> runs the same cycles on that commit, back to back.
bench-cycle: $(STAMP)
	$(BIN)/pickdemo bench-cycle --trials 20 $(if $(COMPARE),--compare $(COMPARE))

bench: $(STAMP)
	$(BIN)/pickdemo bench --trials 20

# 1 vs 2 local workers and a 1- vs 2-node Ray cluster on loopback, the same 80 trials each (the paper's five x 16 seeds; ray is in .[dev]).
# What a command costs around its work: --help, a run's and a one-trial bench's fixed cost; COMPARE=<commit> side by side.
bench-start: $(STAMP)
	$(BIN)/python -m tools.start_bench $(if $(COMPARE),--compare $(COMPARE))

# Issue 31's held-out objects (tools/heldout.py): picks, table-coloured boxes, plain round URDFs, clearing; then the table.
bench-heldout: $(STAMP)
	bash tools/heldout_acceptance.sh logs/acceptance
	$(BIN)/python -m tools.heldout table --bench-out logs/acceptance

bench-scaling: $(STAMP)
	$(BIN)/python -m tools.scaling --objects paper --trials 16 --first-seed 4000

clean:
	rm -rf $(VENV) .pytest_cache
