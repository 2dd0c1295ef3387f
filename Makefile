# jumpbot: `make demo` (install + run the showcase), `make test` (install with test extras +
# run the whole suite), `make bench` (timings against Pinocchio and MuJoCo; exit status 1
# when a target is missed).
#
# Each step says what it does before it starts: the installs take a minute or two on a
# fresh machine (pip shows its progress), then `python -m jumpbot.precompile` compiles the
# numba kernels into their disk cache (a few minutes of CPU the first time, each kernel
# module announced on stderr; about 2 s once they are cached).
# `make test` also installs Chromium (Debian package `chromium`, through apt-get) where it
# is missing, for the HTML viewer's browser test; a
# machine where it cannot be installed (not root, no sudo, no apt) still runs the suite
# and that one test is skipped, saying why.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
OUT    ?= out

.PHONY: demo test docs bench clean chromium precompile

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

precompile: $(VENV)/.installed
	@echo "==> compiling the numba kernels ahead of use (a few minutes of CPU the first time, each kernel module announced; seconds once cached)"
	$(BIN)/python -m jumpbot.precompile

demo: $(VENV)/.installed
	@$(MAKE) --no-print-directory precompile
	@echo "==> jumpbot jump: the paper robot's designed jump (lands in 97 % of wrong models, docs/jump_design.md) into $(OUT)/jump (open viewer.html)"
	$(BIN)/jumpbot jump --robot paper --program examples/programs/paper_design.toml --out $(OUT)/jump
	@echo "==> jumpbot jump: humanoid4_actuated's highest jump landing in 95 % of wrong models (80 mm) into $(OUT)/jump_humanoid4"
	$(BIN)/jumpbot jump --robot examples/robots/humanoid4_actuated.toml --program examples/programs/humanoid4_actuated_highest.toml --out $(OUT)/jump_humanoid4
	@echo "==> jumpbot flight: one flight of the paper robot into $(OUT)/flight"
	$(BIN)/jumpbot flight --robot paper --out $(OUT)/flight
	@echo "==> jumpbot paper: the paper's four tracking cases into $(OUT)/paper"
	$(BIN)/jumpbot paper --out $(OUT)/paper

# headless Chromium renders the viewer page in tests/test_viewer.py; never fatal
chromium:
	@if command -v chromium >/dev/null 2>&1; then \
	  echo "==> chromium found ($$(command -v chromium)): the viewer's browser test will run"; \
	else \
	  echo "==> installing chromium with apt-get (headless Chromium for the viewer's browser test, tests/test_viewer.py; a minute or two)"; \
	  if [ "$$(id -u)" = 0 ]; then SUDO=; else SUDO="sudo -n"; fi; \
	  if ( $$SUDO apt-get update && $$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends chromium ) && command -v chromium >/dev/null 2>&1; then \
	    echo "==> chromium installed ($$(command -v chromium))"; \
	  else \
	    echo "==> could not install chromium (needs root or passwordless sudo, and apt-get): the viewer's browser test will be SKIPPED; install the package 'chromium' to run it"; \
	  fi; \
	fi

test: $(VENV)/.installed-test chromium
	@$(MAKE) --no-print-directory precompile
	@echo "==> running the test suite (about ten minutes on 2 cores)"
	$(BIN)/python -m pytest -n 2 --dist loadgroup -q

docs: $(VENV)/.installed-test
	@echo "==> building the documentation into $(OUT)/docs (mkdocs build --strict: a broken link fails it)"
	$(BIN)/python -m mkdocs build --strict --site-dir $(OUT)/docs
	@echo "==> open $(OUT)/docs/index.html"

bench: $(VENV)/.installed-test
	@echo "==> running the benchmarks (bench/run.py: exit status 1 when a target is missed)"
	$(BIN)/python bench/run.py

clean:
	rm -rf $(VENV) $(OUT) .pytest_cache .hypothesis
