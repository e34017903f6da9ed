# Every target sets up .venv/ itself when it is missing or older than pyproject.toml.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: serve translate test lint format bench figures evaluate clean studio studio-figure

# The studio page (docs/studio.md): built from studio/ with npm into service/studio_static/,
# which ships in the wheel. Rebuilt when a source is newer than the bundle; `npm ci` runs when
# the lockfile is newer than the installed node_modules.
STUDIO_BUNDLE := service/studio_static/studio.js
STUDIO_SOURCES := $(wildcard studio/src/*.js studio/src/examples/*) studio/index.html \
	studio/studio.css studio/build.mjs studio/package.json $(wildcard examples/*.plan) \
	$(wildcard controller/scenes/*.json)

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet -e '.[dev,cluster]'
	# compile the control cycle's numba kernels into their on-disk cache (15-30 s, once)
	$(BIN)/python -c "from symbolink.controller import warm_up; warm_up()"
	touch $(STAMP)

studio/node_modules/.package-lock.json: studio/package-lock.json
	cd studio && npm ci --no-audit --no-fund

$(STUDIO_BUNDLE): studio/node_modules/.package-lock.json $(STUDIO_SOURCES)
	cd studio && npm run build

## Build the studio page (npm ci && npm run build in studio/) when missing or out of date.
studio: $(STUDIO_BUNDLE)

## The README's first command: the planning service on 127.0.0.1:8000, bundled ontology and robot.
serve: $(STAMP) studio
	$(BIN)/symbolink serve

## Translate the bundled pancake plan into constraint sets (tables per step and chain).
translate: $(STAMP)
	$(BIN)/symbolink translate examples/pancake.plan

## The whole test suite, lint and architecture contracts included.
test: $(STAMP) studio
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/lint-imports
	$(BIN)/python -m pytest

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/lint-imports

format: $(STAMP)
	$(BIN)/ruff format .
	$(BIN)/ruff check --fix .

## Run every bench/NAME.py and collect their last-line JSON into docs/benchmarks.md.
## The HTTP benchmark needs wrk: installed with apt-get when missing (root), else stop.
bench: $(STAMP)
	@command -v wrk >/dev/null || (command -v apt-get >/dev/null && [ "$$(id -u)" = 0 ] && \
	  (apt-get install -y -qq wrk || (apt-get update -qq && apt-get install -y -qq wrk))) || \
	  { echo "make bench needs wrk (the HTTP load generator): apt-get install wrk"; exit 1; }
	$(BIN)/python bench/collect.py

## Table I on the paper's scene and box (10 seeds x 30 trials, both modes with the reach
## look-ahead, beside the paper).
evaluate: $(STAMP)
	$(BIN)/symbolink evaluate --jobs 0 --scene paper --controller both --seeds 10 --lookahead

## Regenerate every figure in docs/figures/ and the evaluation results in docs/results/.
PHYSICS_RUN = $(BIN)/symbolink evaluate --jobs 0 --no-progress --scene paper --box paper \
	--controller dls --seeds 1 --trials 8 --physics
figures: $(STAMP)
	mkdir -p docs/figures docs/results
	$(BIN)/symbolink figures docs/figures
	$(BIN)/symbolink evaluate --jobs 0 --no-progress --scene paper --box paper --controller both \
		--seeds 10 --trials 10 --physics --physics-plot docs/figures/physics_nominal_replay.png \
		--json docs/results/table1_paper_box.json --plot docs/figures/table1_paper_box.png
	$(BIN)/symbolink evaluate --jobs 0 --no-progress --scene paper --sweep --trials 8 \
		--json docs/results/mount_sweep.json --plot docs/figures/mount_sweep.png
	$(BIN)/symbolink evaluate --jobs 0 --no-progress --scene paper --box 0.6,0.6,0.6 \
		--controller both --trials 8 --json docs/results/table1_cube.json
	$(BIN)/symbolink evaluate --jobs 0 --no-progress --scene paper --controller both --seeds 5 \
		--trials 10 --posture --json docs/results/table1_posture.json
	# the reach look-ahead (docs/controller.md §12): the main table, 30 trials at seed 0, the cube
	$(BIN)/symbolink evaluate --jobs 0 --no-progress --scene paper --box paper --controller both \
		--seeds 10 --trials 10 --lookahead --json docs/results/table1_lookahead.json
	$(BIN)/symbolink evaluate --jobs 0 --no-progress --scene paper --box paper --controller both \
		--seed 0 --seeds 1 --trials 30 --lookahead --json docs/results/table1_lookahead_30.json
	$(BIN)/symbolink evaluate --jobs 0 --no-progress --scene paper --box 0.6,0.6,0.6 \
		--controller both --trials 8 --lookahead --json docs/results/table1_cube_lookahead.json
	$(BIN)/symbolink evaluate --jobs 0 --no-progress --scene paper --sweep --trials 8 --lookahead \
		--json docs/results/mount_sweep_lookahead.json
	# the physics comparison of the paper's plan and the one written for physics (seed 0, 8 trials)
	$(PHYSICS_RUN) --json docs/results/physics_paper_plan_seed0.json
	$(PHYSICS_RUN) --plan examples/pancake_physical.plan --json docs/results/physics_physical_plan_seed0.json
	$(PHYSICS_RUN) --no-collisions --json docs/results/physics_paper_plan_seed0_no_collisions.json
	$(PHYSICS_RUN) --plan examples/pancake_physical.plan --no-collisions \
		--physics-plot docs/figures/physics_physical_plan_replay.png \
		--json docs/results/physics_physical_plan_seed0_no_collisions.json
	# seed 1 of the physical plan, the scripted lever flip and rake-and-lever (docs/evaluation.md, "Physics")
	$(PHYSICS_RUN) --seed 1 --plan examples/pancake_physical.plan \
		--json docs/results/physics_physical_plan_seed1.json
	$(PHYSICS_RUN) --seed 1 --plan examples/pancake_physical.plan --no-collisions \
		--json docs/results/physics_physical_plan_seed1_no_collisions.json
	$(BIN)/python scripts/physics_slow_flips.py --figure docs/figures/physics_lever_flip.png
	$(BIN)/python scripts/physics_rake_lever.py --figure docs/figures/physics_rake_lever.png
	# the rake-and-lever plan through the controller (collision avoidance on), seeds 0 to 3
	$(PHYSICS_RUN) --plan examples/pancake_lever.plan \
		--physics-plot docs/figures/physics_lever_plan_replay.png \
		--json docs/results/physics_lever_plan_seed0.json
	for s in 1 2 3; do $(PHYSICS_RUN) --seed $$s --plan examples/pancake_lever.plan \
		--json docs/results/physics_lever_plan_seed$$s.json || exit 1; done
	$(BIN)/symbolink instances --step approach --n 40 --plot docs/figures/fig5_approach_instances.png
	$(BIN)/symbolink instances --step lift --without co --n 40 --plot docs/figures/fig6_lift_instances.png
	$(BIN)/symbolink run --plot docs/figures/pancake_run.png > docs/results/pancake_run.txt
	$(MAKE) studio-figure

## docs/figures/studio.png: the browser tests' screenshot of the replay (needs /usr/bin/chromium).
studio-figure: $(STAMP) studio
	rm -rf build/studio-screenshots
	SYMBOLINK_SCREENSHOT_DIR=build/studio-screenshots $(BIN)/python -m pytest -q tests/studio -p no:cacheprovider
	test -f build/studio-screenshots/studio.png  # the browser tests ran (not skipped)
	cp build/studio-screenshots/studio.png docs/figures/studio.png

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache .ruff_cache studio/node_modules service/studio_static
