# jumpbot: `make demo` (install + run the showcase), `make test` (install with test extras +
# run the whole suite), `make bench` (timings against Pinocchio and MuJoCo; exit status 1
# when a target is missed).
#
# Each step says what it does before it starts: the installs take a minute or two on a
# fresh machine (pip shows its progress), and the first run compiles the numba kernels
# (about 30 s, announced on stderr).
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
OUT    ?= out

.PHONY: demo test bench clean

$(BIN)/python:
	@echo "==> creating the virtual environment $(VENV) with $(PYTHON)"
	$(PYTHON) -m venv $(VENV)
	@echo "==> upgrading pip in $(VENV)"
	$(BIN)/python -m pip install --upgrade pip

$(VENV)/.installed: $(BIN)/python pyproject.toml
	@echo "==> installing jumpbot and its dependencies into $(VENV) (numpy, scipy, numba, matplotlib, pandas, pyarrow; a minute or two the first time)"
	$(BIN)/python -m pip install --progress-bar on -e .
	@touch $@
	@echo "==> installed"

$(VENV)/.installed-test: $(BIN)/python pyproject.toml
	@echo "==> installing jumpbot with its test extras into $(VENV) (adds pytest, hypothesis, SymPy, Pinocchio, MuJoCo; a few minutes the first time)"
	$(BIN)/python -m pip install --progress-bar on -e '.[test]'
	@touch $@ $(VENV)/.installed
	@echo "==> installed"

demo: $(VENV)/.installed
	@echo "==> jumpbot flight: one flight of the paper robot into $(OUT)/flight"
	$(BIN)/jumpbot flight --robot paper --out $(OUT)/flight
	@echo "==> jumpbot paper: the paper's four tracking cases into $(OUT)/paper"
	$(BIN)/jumpbot paper --out $(OUT)/paper

test: $(VENV)/.installed-test
	@echo "==> running the test suite (about a minute; longer on the first run, which compiles the kernels)"
	$(BIN)/python -m pytest -n 2 -q

bench: $(VENV)/.installed-test
	@echo "==> running the benchmarks (bench/run.py: exit status 1 when a target is missed)"
	$(BIN)/python bench/run.py

clean:
	rm -rf $(VENV) $(OUT) .pytest_cache .hypothesis
