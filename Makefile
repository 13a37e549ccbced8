# Two commands: `make demo` (the main job) and `make test` (creates .venv on first use).
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: test demo bench mutate golden lint clean

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	# torch first, pinned, so pip takes the CPU build from local disk (never a CUDA build)
	$(PY) -m pip install -q torch==2.13.0
	$(PY) -m pip install -q -e '.[dev,mlp,ray,design,mujoco]'
	touch $(STAMP)

test: $(STAMP)
	$(PY) -m ruff check graspsim tests bench
	$(PY) -m pytest -q

# re-runnable: each run replaces demo-out/results.csv and demo-out/demo.rrd (the demo's own
# folder, nothing else); `graspsim demo --out DIR` keeps results elsewhere
demo: $(STAMP)
	@echo "make demo: replacing demo-out/results.csv and demo-out/demo.rrd (--force)"
	$(VENV)/bin/graspsim demo --out demo-out --force
	@echo "graspsim is at $(VENV)/bin/graspsim (or: source $(VENV)/bin/activate)"

bench: $(STAMP)
	@for f in bench/*.py; do [ $$f = bench/mutations.py ] && continue; echo "== $$f"; $(PY) $$f || exit 1; done

# break the code that decides results one bug at a time; every mutation must be caught (slow)
mutate: $(STAMP)
	$(PY) bench/mutations.py

# rewrite tests/pipeline/demo_golden.csv after a deliberate change of the demo's verdicts
golden: $(STAMP)
	$(PY) tests/pipeline/golden_demo.py

lint: $(STAMP)
	$(PY) -m ruff check graspsim tests bench

clean:
	rm -rf $(VENV) demo-out .pytest_cache
