# omnimanip: set-up, demo, tests, and the pipeline's stages as file targets on a run directory.
#   make demo                          set up, capture a simulated task, run all seven stages (the robot
#                                      executes in simulation), print the outcome and where the recording is
#   make test                          set up, run the test suite
#   make RUN=runs/x segment            run one stage (and what it needs) when stale
#   make RUN=runs/x TASK=pour_tea all  capture a simulated task into runs/x when it has no observation, run all
#   make RUN=runs/x status             what is up to date, what is stale and why
#   make bench                         the default benchmark table (all tasks, 10 reporting seeds each):
#                                      runs/bench/report.md, report.json, plots/ (BENCH_ARGS: more options)
# Each stage target is the file RUN/.stamps/<stage>, rewritten only when that stage's outputs change,
# so make rebuilds exactly what is stale; ARGS passes options (e.g. ARGS="--set segment.backend=oracle").

SHELL := /bin/bash
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
OMNI := $(BIN)/omnimanip
RUN ?= runs/demo
TASK ?=
SEED ?= 0
ARGS ?=
DEMO_TASK ?= pick_cup_on_dish
DEMO_SEED ?= 0
DEMO_SIZE ?= 320x240
STAGES := segment mesh canonicalize primitives rrc solve execute
S := $(RUN)/.stamps
export MUJOCO_GL ?= egl

.PHONY: setup demo test lint bench status all observation $(STAGES)

setup: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml
	@if ! ldconfig -p 2>/dev/null | grep -q libusb-1.0.so.0; then \
	  echo "setup: open3d needs the Debian package libusb-1.0-0; installing it with apt-get"; \
	  if [ "$$(id -u)" = 0 ]; then apt-get update -qq && apt-get install -y -qq libusb-1.0-0; \
	  else sudo apt-get update -qq && sudo apt-get install -y -qq libusb-1.0-0; fi; \
	fi
	@test -x $(BIN)/python || (echo "setup: creating $(VENV)"; $(PYTHON) -m venv $(VENV))
	@echo "setup: installing torch 2.13.0 (CPU build) first, then omnimanip with its dev extras"
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q torch==2.13.0
	$(BIN)/python -m pip install -q -e '.[dev]'
	@touch $@

demo: setup
	@rm -rf runs/demo
	$(OMNI) sim capture $(DEMO_TASK) --seed $(DEMO_SEED) --size $(DEMO_SIZE) --out runs/demo
	@$(OMNI) run runs/demo; status=$$?; \
	  $(OMNI) status runs/demo; \
	  echo; \
	  echo "demo results: runs/demo (artifacts per stage; recording: runs/demo/recording.rrd, open with 'rerun runs/demo/recording.rrd' or 'omnimanip view runs/demo')"; \
	  exit $$status

test: setup
	$(BIN)/python -m pytest -q

lint: setup
	$(BIN)/ruff check omnimanip_cli tests

# the default table: every task, BENCH_TRIALS reporting seeds each, default config, realsense depth noise;
# resumable (the same command skips finished trials); DIR/report.md, DIR/report.json, DIR/plots/
BENCH_DIR ?= runs/bench
BENCH_TRIALS ?= 10
BENCH_WORKERS ?= 2
BENCH_ARGS ?=
bench: setup
	$(OMNI) bench --tasks all --trials $(BENCH_TRIALS) --seed-start 10000 --workers $(BENCH_WORKERS) \
	  --set viz.enabled=false --out $(BENCH_DIR) $(BENCH_ARGS)

# ---------------------------------------------------------------- stages on RUN
observation: setup
	@if [ ! -f $(RUN)/observation/task.json ]; then \
	  if [ -z "$(TASK)" ]; then echo "$(RUN) has no observation: give TASK=<id> (omnimanip sim list) or use omnimanip init"; exit 2; fi; \
	  $(OMNI) sim capture $(TASK) --seed $(SEED) --out $(RUN); \
	fi

status: observation
	$(OMNI) status $(RUN) $(ARGS)

all: execute

$(STAGES): observation
	@$(OMNI) status $(RUN) --stamps $(ARGS)
	@$(MAKE) --no-print-directory RUN=$(RUN) ARGS='$(ARGS)' $(S)/$@

$(S)/segment: $(S)/observation $(S)/segment.params
	$(OMNI) segment $(RUN) $(ARGS)
$(S)/mesh: $(S)/segment $(S)/mesh.params
	$(OMNI) mesh $(RUN) $(ARGS)
$(S)/canonicalize: $(S)/mesh $(S)/canonicalize.params
	$(OMNI) canonicalize $(RUN) $(ARGS)
$(S)/primitives: $(S)/canonicalize $(S)/primitives.params
	$(OMNI) primitives $(RUN) $(ARGS)
$(S)/rrc: $(S)/primitives $(S)/rrc.params
	$(OMNI) rrc $(RUN) $(ARGS)
$(S)/solve: $(S)/rrc $(S)/solve.params
	$(OMNI) solve $(RUN) $(ARGS)
$(S)/execute: $(S)/solve $(S)/execute.params
	$(OMNI) execute $(RUN) $(ARGS)
