# cagebench: `make demo` runs the main job on the default case, `make test` runs the tests.
# Both create the virtual environment .venv/ on first use.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
CASE   ?= geometry/6208-crown-improved.toml
DEMO   := results/demo

.PHONY: install demo test bench mesh-study study seed-studies seed-000 seed-001 seed-001-flexible seed-003 seed-004 search search-tiny ccx-crosscheck a1-table strength-trends rebaseline throughput clean-results

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	$(BIN)/cagebench check $(CASE)
	$(BIN)/cagebench mesh $(CASE) --out $(DEMO)/mesh
	$(BIN)/cagebench render-mesh $(CASE) --mesh $(DEMO)/mesh --out $(DEMO)/cage.png
	$(BIN)/cagebench modes $(CASE) --mesh $(DEMO)/mesh --out $(DEMO)/flexbody --render
	$(BIN)/cagebench simulate $(CASE) --flexbody $(DEMO)/flexbody/flexbody.h5 --out $(DEMO)/run
	@echo "demo results in $(DEMO)/"

# the tests in TEST_WORKERS processes (pytest-xdist), a test file's tests in one of them
TEST_WORKERS ?= 2
test: $(STAMP)
	OMP_NUM_THREADS=2 $(BIN)/python -m pytest -q -n $(TEST_WORKERS) --dist loadfile

bench: $(STAMP)
	@for b in benchmarks/bench_*.py; do echo "== $$b"; $(BIN)/python $$b || exit 1; done
	@echo "== benchmarks/bench_dynamics.py --flexible"; $(BIN)/python benchmarks/bench_dynamics.py --flexible
	@echo "== benchmarks/flex_convergence.py"; $(BIN)/python benchmarks/flex_convergence.py

mesh-study: $(STAMP)
	$(BIN)/python benchmarks/mesh_study.py
	$(BIN)/python benchmarks/mesh_study.py --ball-loads --refines 1.5 1.0

# design-of-experiments study of the 6208 cage on a local Dask cluster (8 points, ~2 min)
study: $(STAMP)
	$(BIN)/cagebench study geometry/studies/6208-doe.toml --out results/doe

# seed 002's four studies (docs/studies.md "Seed 002's studies"; 54 points, 31 bodies: long)
seed-studies: $(STAMP)
	for s in structure-oat speed-sweep speed-change baseline-vs-improved; do \
	  $(BIN)/cagebench study geometry/studies/6208-$$s.toml --out results/$$s || exit $$?; done

# the investigations of seeds 000, 001, 003, 004, rigid cage (docs/studies.md "The other seeds' studies")
seed-000 seed-001 seed-003 seed-004: $(STAMP)
	$(BIN)/cagebench study $(filter-out %-flexible.toml,$(wildcard geometry/studies/$(subst -,,$@)-*.toml)) --out results/$(subst -,,$@)

seed-001-flexible: $(STAMP)
	$(BIN)/cagebench study geometry/studies/seed001-cmg-moment-flexible.toml --out results/seed001-flexible

# design search of the 6208 cage (docs/studies.md "Design search"): 4 parameters, 27 points
search: $(STAMP)
	$(BIN)/cagebench optimize geometry/studies/6208-optimize.toml --out results/search

# the same on the test mesh, 2 parameters, 9 points (~10 min on the shared 2-core machine)
search-tiny: $(STAMP)
	$(BIN)/cagebench optimize geometry/studies/6208-optimize-tiny.toml --out results/search-tiny

# independent-solver check against CalculiX (needs ccx: apt-get install calculix-ccx)
ccx-crosscheck: $(STAMP)
	$(BIN)/python benchmarks/ccx_crosscheck.py --production

# A1 reference runs (rigid cage 0.1 s, flexible cage with stress 0.5 s; 5-20 min with the
# load and the caches: the first flexible run meshes and builds the flexible body) and their
# table (JSON + Markdown): cage speed, orbit, land vs pocket forces, torque split, stress
a1-table: $(STAMP)
	$(BIN)/python benchmarks/a1_table.py --run --config $(CASE) --out results/bench/a1

# seed 002's strength trends (8 flexible runs of 0.03 s: speed, 80 °C, clearance, bottom,
# baseline vs improved at 25 and 80 °C; ~10-20 min), for a1_table.py --trends
strength-trends: $(STAMP)
	$(BIN)/python benchmarks/strength_trends.py --json results/bench/a1/trends.json

# regression baselines (tests/reference/README.md): shows old / new / difference / tolerance
# per figure; writes tests/reference/regression.json and the render only with WRITE=1 (~3 min)
rebaseline: $(STAMP)
	OMP_NUM_THREADS=2 $(BIN)/python benchmarks/rebaseline.py $(if $(WRITE),--write)

# study throughput (docs/studies.md "Throughput"): the 162-point factorial of the four
# structural parameters at 25 and 80 °C, 0.05 s each (long: about 1.5 h), or its first
# POINTS=N points; SCALING=1: 8 points on 1 worker, then on 2, and the speed-up;
# SET="mesh.sector=true": an override for every point
throughput: $(STAMP)
	$(BIN)/python benchmarks/study_throughput.py $(if $(POINTS),--points $(POINTS)) $(if $(SCALING),--scaling) $(foreach s,$(SET),--set $(s))

clean-results:
	rm -rf results/demo
