# mavtrack: the two entry points are `make demo` and `make test`; both install what they need.
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=
# The default build includes the ROS 1 bag library, node and tests (docs/ROS.md).
ROS_FLAGS ?= -DMAVTRACK_ROS=ON

.PHONY: all deps build demo test bench asan fuzz format format-check clean

all: build

deps:
	@bash scripts/install-deps.sh

$(BUILD)/build.ninja: | deps
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release $(ROS_FLAGS) $(CMAKE_FLAGS)

build: deps $(BUILD)/build.ninja
	cmake --build $(BUILD) -j $(JOBS)

demo: build
	$(BUILD)/apps/mavtrack/mavtrack demo

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

# Benchmarks with the PCL baseline: installs the bench profile, then reconfigures to find PCL.
bench: deps
	@bash scripts/install-deps.sh bench
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release $(ROS_FLAGS) $(CMAKE_FLAGS)
	cmake --build $(BUILD) -j $(JOBS)
	bash scripts/run-benchmarks.sh $(BUILD)

# Tests under AddressSanitizer + UndefinedBehaviorSanitizer (clang): every test but the long
# OnePath runs of every shipped scenario (label "long", tests/CMakeLists.txt).
asan:
	@bash scripts/install-deps.sh dev
	CC=clang CXX=clang++ cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DMAVTRACK_SANITIZE=ON -DMAVTRACK_WERROR=ON -DMAVTRACK_BENCH=OFF -DMAVTRACK_ROS=OFF $(CMAKE_FLAGS)
	cmake --build build-asan -j $(JOBS)
	ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  ctest --test-dir build-asan --output-on-failure -j $(JOBS) -LE long

# libFuzzer on every reader (clang 14, ASan+UBSan), FUZZ_SECONDS per target (docs/RELIABILITY.md).
FUZZ_SECONDS ?= 60
fuzz:
	@bash scripts/install-deps.sh dev
	bash scripts/run-fuzzers.sh $(FUZZ_SECONDS)

format:
	clang-format -i $$(git ls-files '*.cpp' '*.hpp')

format-check:
	@bash scripts/install-deps.sh dev
	clang-format --dry-run --Werror $$(git ls-files '*.cpp' '*.hpp')

clean:
	rm -rf $(BUILD) build-asan build-fuzz
