# Ricci: the two commands a newcomer needs are `make demo` and `make test`.
BUILD      ?= build
FUZZ_BUILD ?= build-fuzz
JOBS       ?= $(shell nproc)
CMAKE_ARGS ?=
FUZZ_SECONDS ?= 600
FUZZERS    := fuzz_obj fuzz_off fuzz_ply fuzz_stl fuzz_flow fuzz_map fuzz_order
DEMO_MESH  := tests/data/cat_head.obj
PREFIX     ?= /usr/local

.PHONY: all deps build test demo bench fuzz fuzz-build fuzz-smoke clean install

all: build

deps:
	@scripts/install-deps.sh

build: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_ARGS)
	cmake --build $(BUILD) -j $(JOBS)

# The CLI, the library with its headers and the Python module `ricci` under PREFIX.
install: build
	cmake --install $(BUILD) --prefix $(PREFIX)

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)
	$(MAKE) --no-print-directory fuzz-smoke

demo: build
	$(BUILD)/bin/ricci info $(DEMO_MESH)
	@mkdir -p demo-out
	$(BUILD)/bin/ricci flow $(DEMO_MESH) --target flat --fixed-boundary --progress \
	  --metric-out demo-out/cat_head.metric --report demo-out/cat_head.flow.json
	$(BUILD)/bin/ricci map $(DEMO_MESH) --to disk --progress -o demo-out/cat_head_disk.obj \
	  --domain-out demo-out/cat_head_disk_domain.obj --report demo-out/cat_head_disk.json \
	  --svg demo-out/cat_head_disk.svg --png demo-out/cat_head_disk.png --checks 8
	$(BUILD)/bin/ricci view $(DEMO_MESH) demo-out/cat_head_disk.obj -o demo-out/cat_head_view.html \
	  || echo 'demo: no web page (this build has no three.js; see scripts/install-deps.sh)'
	$(BUILD)/bin/ricci map tests/data/torus.obj --progress -o demo-out/torus_uv.obj \
	  --domain-out demo-out/torus_cover.obj --copies 2 --report demo-out/torus.json \
	  --svg demo-out/torus.svg --png demo-out/torus.png --checks 4
	$(BUILD)/bin/ricci map tests/data/double-torus.obj --progress -o demo-out/double_torus_uv.obj \
	  --domain-out demo-out/double_torus_tiles.obj --copies 1 --report demo-out/double_torus.json \
	  --svg demo-out/double_torus.svg --png demo-out/double_torus.png
	@echo 'demo: flat metric and disk map of cat_head, flat torus of torus.obj, Fuchsian group of'
	@echo '      double-torus.obj: meshes with UVs, domains, JSON reports and pictures (SVG domain,'
	@echo '      PNG checkerboard) in demo-out/; open demo-out/cat_head_view.html in a browser'

bench: build
	$(BUILD)/bin/bench_io
	$(BUILD)/bin/bench_flow --json bench/results.json
	$(BUILD)/bin/bench_map
	$(BUILD)/bin/bench_closed

# libFuzzer targets, built with clang in their own tree. `make fuzz` runs each for FUZZ_SECONDS
# (10 minutes); `make test` runs each for 30 s (fuzz-smoke).
fuzz-build: deps
	CXX=clang++ cmake -S . -B $(FUZZ_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DRICCI_BUILD_FUZZ=ON -DRICCI_BUILD_TESTS=OFF -DRICCI_BUILD_BENCH=OFF $(CMAKE_ARGS)
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target $(FUZZERS)

fuzz: fuzz-build
	@for f in $(FUZZERS); do scripts/run-fuzzer.sh $(FUZZ_BUILD)/bin/$$f $(FUZZ_SECONDS) || exit 1; done

fuzz-smoke: fuzz-build
	@for f in $(FUZZERS); do scripts/run-fuzzer.sh $(FUZZ_BUILD)/bin/$$f 30 || exit 1; done

clean:
	rm -rf $(BUILD) $(FUZZ_BUILD)
