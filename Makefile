# exmo: the two commands a newcomer needs are `make run` and `make test`; both set themselves up.
BUILD       ?= build
CHECK_BUILD ?= build-check
JOBS        ?= $(shell nproc)

# Debian packages the build, the tests and the benchmarks need (Boost's Beast and Asio for
# `exmo serve`, urdfdom for `exmo machine import-urdf`, pugixml for LandXML design surfaces;
# pybind11, numpy, pytest, matplotlib and pandas for the Python module, docs/python.md, with venv,
# pip, setuptools and wheel for its `pip install .`; curl for the README's curl examples, which
# the docs check runs).
DEBIAN_PACKAGES := cmake ninja-build g++ make pkg-config curl \
  libeigen3-dev libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libfmt-dev \
  libgtest-dev libgmock-dev libbenchmark-dev clang-format \
  libboost-dev liburdfdom-dev libtinyxml-dev libpugixml-dev \
  python3-dev pybind11-dev python3-numpy python3-pytest python3-matplotlib python3-pandas \
  python3-venv python3-pip python3-setuptools python3-wheel
# Debian packages the report and the desk need: node and npm to install web/'s packages (uPlot,
# bundled into report.html at build time; Vite and TypeScript, which build the desk that
# `exmo serve` embeds; playwright-core), and Chromium for the browser tests.
# Each is package:command, and is left alone when its command is already there (a node from
# elsewhere brings its own npm, which Debian's npm package would conflict with).
DEBIAN_TOOLS := nodejs:node npm:npm chromium:chromium
# npm writes this file last when it installs web/node_modules from the lockfile.
WEB_MODULES := web/node_modules/.package-lock.json

# Debian packages only `make fuzz` needs: clang and its libFuzzer runtime.
FUZZ_PACKAGES := clang libclang-rt-dev
FUZZ_BUILD    ?= build-fuzz
# Seconds each fuzz target runs in `make fuzz` (0: no limit), and, if set, the executions after
# which it stops sooner (docs/reliability.md's runs: FUZZ_SECONDS=0 FUZZ_RUNS=1000000).
FUZZ_SECONDS  ?= 300
FUZZ_RUNS     ?=
FUZZ_TARGETS  := program_yaml machine_yaml recording_csv urdf api_json

SUDO := $(shell [ "$$(id -u)" -eq 0 ] || echo sudo)

.PHONY: deps configure build run test bench check docs fuzz format clean

deps:
	@missing=""; for p in $(DEBIAN_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	for tool in $(DEBIAN_TOOLS); do \
	  command -v $${tool#*:} >/dev/null 2>&1 || missing="$$missing $${tool%%:*}"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "make deps: installing$$missing"; \
	  $(SUDO) apt-get update -q && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -q --no-install-recommends $$missing; \
	else echo "make deps: all Debian packages present"; fi
	@if [ ! -f $(WEB_MODULES) ] || [ web/package-lock.json -nt $(WEB_MODULES) ]; then \
	  echo "make deps: npm ci in web/"; \
	  (cd web && npm ci --no-audit --no-fund) && touch $(WEB_MODULES); \
	else echo "make deps: web/node_modules matches web/package-lock.json"; fi

$(BUILD)/build.ninja: CMakeLists.txt
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release

configure: deps $(BUILD)/build.ninja

build: configure
	cmake --build $(BUILD) -j $(JOBS)

# The main job on the bundled default: the default machine, a worked fk/ik, and the paper's
# Fig. 1 PTP1 program planned into out/ptp1-fig1/ (set points, summary and report.html), then
# simulated closed loop into out/ptp1-fig1-sim/ (tracking, metrics, and Fig. 6 in the report).
# It builds the CLI alone (with the report's and the desk's assets it embeds), not the tests
# and benchmarks that `make build` and `make test` build too.
run: configure
	cmake --build $(BUILD) -j $(JOBS) --target exmo_cli
	./$(BUILD)/exmo machine show exact
	./$(BUILD)/exmo fk --machine exact --cylinders 1.2,1.2,1.2
	./$(BUILD)/exmo ik --machine exact --tip "2207.879 mm,127.090 mm" --bucket-angle -2.340554838
	./$(BUILD)/exmo plan examples/ptp1-fig1.yaml --out out/ptp1-fig1
	./$(BUILD)/exmo simulate examples/ptp1-fig1.yaml --out out/ptp1-fig1-sim

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

bench: build
	./$(BUILD)/exmo_bench

# Rewrites the command outputs quoted in README.md and docs/ that the binary no longer prints
# (tools/docs_check.py; `make test` fails while one is stale).
docs: build
	python3 tools/docs_check.py --build $(BUILD) --write

# The whole suite under AddressSanitizer and UBSan, in a build tree of its own. Sanitized code is
# many times slower, so every randomized run takes 20 programs (same seeds): the 10,000 random
# PTP2 programs per timing mode of `make test` are cut to 20, the others keep their 20.
check: deps
	cmake -S . -B $(CHECK_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Debug -DEXMO_SANITIZE=ON -DEXMO_BUILD_BENCH=OFF
	cmake --build $(CHECK_BUILD) -j $(JOBS)
	cd $(CHECK_BUILD) && EXMO_STRESS_PROGRAMS=20 ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp UBSAN_OPTIONS=print_stacktrace=1 ctest --output-on-failure -j $(JOBS)

# Each libFuzzer target (fuzz/, docs/reliability.md "Fuzzing") for FUZZ_SECONDS, under ASan and
# UBSan, starting from its regression corpus fuzz/corpus/TARGET/; new inputs go to
# $(FUZZ_BUILD)/corpus/TARGET/, a failing one to $(FUZZ_BUILD)/TARGET-crash-*: copy that into
# fuzz/corpus/TARGET/ with the fix, and `make test` runs it from then on.
fuzz: deps
	@missing=""; for p in $(FUZZ_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "make fuzz: installing$$missing"; \
	  $(SUDO) apt-get update -q && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -q --no-install-recommends $$missing; \
	fi
	CC=clang CXX=clang++ cmake -S . -B $(FUZZ_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DEXMO_FUZZ=ON -DEXMO_BUILD_TESTS=OFF -DEXMO_BUILD_BENCH=OFF -DEXMO_BUILD_EXAMPLES=OFF \
	  -DEXMO_BUILD_PYTHON=OFF
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target $(addprefix fuzz_,$(FUZZ_TARGETS))
	@for t in $(FUZZ_TARGETS); do \
	  mkdir -p $(FUZZ_BUILD)/corpus/$$t; \
	  echo "make fuzz: $$t$(if $(filter-out 0,$(FUZZ_SECONDS)), for $(FUZZ_SECONDS) s)$(if $(FUZZ_RUNS), to $(FUZZ_RUNS) executions)"; \
	  ASAN_OPTIONS=detect_leaks=1 ./$(FUZZ_BUILD)/fuzz/fuzz_$$t -max_total_time=$(FUZZ_SECONDS) \
	    $(if $(FUZZ_RUNS),-runs=$(FUZZ_RUNS)) \
	    -timeout=20 -rss_limit_mb=3072 -print_final_stats=1 \
	    -artifact_prefix=$(FUZZ_BUILD)/$$t- $(FUZZ_BUILD)/corpus/$$t fuzz/corpus/$$t || exit 1; \
	done

format:
	clang-format -i $$(git ls-files '*.cpp' '*.hpp')

clean:
	rm -rf $(BUILD) $(CHECK_BUILD)
