# Monte Carlo campaign (issue 7): dispersed in-process landings across all cores
# (tools/montecarlo/, docs/montecarlo.md). Included by the top-level Makefile after its variables.
#
#   make montecarlo [N=1000] [SEED=2014] [BASE=craters|flat|mix] [RUNNER=pool|dask] [JOBS=cores] [TANK_KG=1300]
#                   [CRATERS_FRACTION=0.2] [DISPERSE=name,name] [STRICT=1] [OUT=build/montecarlo]
#                   [PERILUNE=auto|on|off]  (issue 13's perilune offsets: auto = when the plant accepts the keys)
#   make montecarlo-run RUN_SEED=... BASE=craters|flat [DISPERSE=...] [PERILUNE=...]  (reproduce one run)
#   make nav-campaign [N=200] [SEED=2014] [BASE=flat|craters|mix] [JOBS=2] [PERILUNE=...]  (issue 12's
#                   navigation accuracy targets over dispersed landings -> build/nav_campaign/)
#   make montecarlo-test                                   (the short versions, part of make test)
#
# N, SEED, ... are read here only through $(or ...), so that no default of ours leaks into the
# variables of other fragments.
MC_DIR      := $(BUILD)/montecarlo
MC_TOOL     := -m tools.montecarlo
MC_N         = $(or $(N),1000)
MC_SEED      = $(or $(SEED),2014)
MC_BASE      = $(or $(BASE),craters)
MC_RUNNER    = $(or $(RUNNER),pool)
MC_ARGS      = --n $(MC_N) --seed $(MC_SEED) --base $(MC_BASE) --runner $(MC_RUNNER) \
               $(if $(JOBS),--jobs $(JOBS)) $(if $(TANK_KG),--tank-kg $(TANK_KG)) \
               $(if $(CRATERS_FRACTION),--craters-fraction $(CRATERS_FRACTION)) $(if $(STRICT),--strict) \
               $(if $(DISPERSE),--disperse $(DISPERSE)) $(if $(PERILUNE),--perilune $(PERILUNE))

.PHONY: montecarlo montecarlo-run montecarlo-test nav-campaign

montecarlo: $(LAND_BIN) | $(SETUP) ## dispersed landings on every core (N=1000 SEED=2014 BASE=craters|flat|mix RUNNER=pool|dask) -> build/montecarlo/
	@time $(PY) $(MC_TOOL) campaign $(MC_ARGS) --out $(or $(OUT),$(MC_DIR))

montecarlo-run: $(LAND_BIN) | $(SETUP) ## reproduce one Monte Carlo run (RUN_SEED=... BASE=craters|flat): its scenario and full landing output
	@[ -n "$(RUN_SEED)" ] || { echo "montecarlo-run: RUN_SEED=... is required (the seeds are in build/montecarlo/summary.md)"; exit 1; }
	@$(PY) $(MC_TOOL) run --run-seed $(RUN_SEED) --base $(or $(BASE),craters) $(if $(DISPERSE),--disperse $(DISPERSE)) \
	   $(if $(PERILUNE),--perilune $(PERILUNE)); rc=$$?; \
	 case $$rc in 0|2|3) exit 0;; *) exit $$rc;; esac

# Navigation accuracy (issue 12 section 4): N dispersed landings (default flat: the default sensor
# suite), each report.json "navigation" section against the issue's targets; pass/fail per target
# (the target itself exits 0 unless a runner error: STRICT=1 makes a missed target fail it).
NAV_DIR := $(BUILD)/nav_campaign
NAV_ARGS = --n $(or $(N),200) --seed $(or $(SEED),2014) --base $(or $(BASE),flat) --jobs $(or $(JOBS),2) \
           $(if $(CRATERS_FRACTION),--craters-fraction $(CRATERS_FRACTION)) $(if $(PERILUNE),--perilune $(PERILUNE)) \
           $(if $(STRICT),--strict)
nav-campaign: $(LAND_BIN) | $(SETUP) ## navigation accuracy campaign (N=200 SEED=2014 BASE=flat JOBS=2) -> build/nav_campaign/
	@time $(PY) -m tools.montecarlo.navigation $(NAV_ARGS) --out $(or $(OUT),$(NAV_DIR))

# The short version: 50 runs, 40 on flat ground and 10 on craters (hazard maps scored in process),
# a 10-run navigation campaign (flat), then the runner's tests (pytest: dispersions, scenario files, reproduction, Dask LocalCluster).
# Fails on runner errors, and (tests/montecarlo) when the success rate falls below its floor (100 %).
MC_TEST_DIR := $(MC_DIR)/test
TEST_TARGETS += montecarlo-test
montecarlo-test: $(LAND_BIN) | $(SETUP) ## short Monte Carlo (50 runs: 40 flat, 10 craters) and the runner's tests
	@$(PY) $(MC_TOOL) campaign --n 50 --seed 7 --base mix --craters-fraction 0.2 --out $(MC_TEST_DIR)
	@$(PY) -m tools.montecarlo.navigation --n 10 --seed 7 --base flat --jobs 2 --out $(NAV_DIR)/test
	MC_TEST_DIR=$(MC_TEST_DIR) NAV_TEST_DIR=$(NAV_DIR)/test $(PY) -m pytest -q tests/montecarlo
