# mist: the two commands of the README are `make serve` and `make test`; both install what is
# missing (scripts/install-deps GROUP...), configure and build Release first.
#   make test, test-fast, build     build/ (tests and benchmarks on); groups build + test
#   make mist, serve, render        build-serve/ (only the mist target; tests and benchmarks
#                                   off); groups runtime + build: no test or fuzz toolchain
#   make test-asan, test-tsan       build-asan/, build-tsan/; groups build + test + fuzz (its
#                                   llvm-symbolizer gives sanitizer reports their file:line)
#   make fuzz, fuzz-build           build-fuzz/ (clang); groups build + fuzz
#   make container-test             the container image, built and served (scripts/test-container)
BUILD_DIR ?= build
SERVE_DIR ?= build-serve
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=
SCENE ?= scenes/cornell_box.test
OUT ?=
INSTALL_DEPS = bash scripts/install-deps

.PHONY: all deps configure build mist test test-fast serve render format clean \
	test-asan test-tsan fuzz fuzz-build container-test

all: build

# Bare: the groups build, test and fuzz (see scripts/install-deps). DEPS=... picks others.
DEPS ?=
deps:
	@$(INSTALL_DEPS) $(DEPS)

configure:
	@$(INSTALL_DEPS) build test
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) $(CMAKE_FLAGS) > $(BUILD_DIR).configure.log 2>&1 || (cat $(BUILD_DIR).configure.log; exit 1)

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS) --timeout 900

# Unit tests only (seconds), for the edit-compile loop.
test-fast: build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS) -L fast

# Only the mist executable, in its own folder without tests or benchmarks: what `serve` and
# `render` need (`make test` keeps build/mist).
mist:
	@$(INSTALL_DEPS) runtime build
	@cmake -S . -B $(SERVE_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) -DMIST_BUILD_TESTS=OFF -DMIST_BUILD_BENCHMARKS=OFF $(CMAKE_FLAGS) > $(SERVE_DIR).configure.log 2>&1 || (cat $(SERVE_DIR).configure.log; exit 1)
	@cmake --build $(SERVE_DIR) -j $(JOBS) --target mist

# Render one scene: make render SCENE=scenes/cornell_box.test [OUT=cornell_box.exr]
render: mist
	@./$(SERVE_DIR)/mist render $(SCENE) $(if $(OUT),-o $(OUT),)

# The render server on 127.0.0.1:8080 with the embedded job store in ./var.
serve: mist
	@./$(SERVE_DIR)/mist serve --host 127.0.0.1 --port 8080 --data var --scenes scenes

# The image of docker/Dockerfile built with buildah, mist serving a job from it (docs/container.md).
container-test:
	@$(INSTALL_DEPS) container
	@bash scripts/test-container

# ---- Robustness: sanitizers and fuzzing, each in its own build folder. ----
# Reports (also those of the `mist` processes the cli and server tests spawn) go to files under
# <dir>/sanitizer-logs; scripts/check-sanitizer-logs fails the target when there is any.
ASAN_DIR ?= build-asan
# Labels run under ASan/UBSan. All of them by default; CI picks (see .ci/run).
ASAN_LABELS ?= fast|statistical|image|stress|cli|server
# What to build for them (`all`, or the test executables of those labels plus mist).
ASAN_TARGETS ?= all
TSAN_DIR ?= build-tsan
FUZZ_DIR ?= build-fuzz
FUZZ_SECONDS ?= 60
SANITIZER_COMMON = print_stacktrace=1:halt_on_error=1:abort_on_error=0
test-asan:
	@$(INSTALL_DEPS) build test fuzz
	@cmake -S . -B $(ASAN_DIR) -DCMAKE_BUILD_TYPE=Release -DMIST_SANITIZE=ON > $(ASAN_DIR).configure.log 2>&1 || (cat $(ASAN_DIR).configure.log; exit 1)
	@cmake --build $(ASAN_DIR) -j $(JOBS) --target $(ASAN_TARGETS)
	@rm -rf $(ASAN_DIR)/sanitizer-logs && mkdir -p $(ASAN_DIR)/sanitizer-logs
	@cd $(ASAN_DIR) && \
	  ASAN_OPTIONS=$(SANITIZER_COMMON):detect_leaks=1:log_path=$(CURDIR)/$(ASAN_DIR)/sanitizer-logs/asan \
	  UBSAN_OPTIONS=$(SANITIZER_COMMON):log_path=$(CURDIR)/$(ASAN_DIR)/sanitizer-logs/ubsan \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/tests/sanitizers/lsan.supp \
	  ctest --output-on-failure -j $(JOBS) --timeout 1800 -L '$(ASAN_LABELS)'; \
	  rc=$$?; bash $(CURDIR)/scripts/check-sanitizer-logs $(CURDIR)/$(ASAN_DIR)/sanitizer-logs && exit $$rc

# ThreadSanitizer over the server and queue tests; the `mist` they spawn is the TSan build.
# detect_deadlocks=0: TSan's lock-order detector aborted `mist serve` inside SQLite (CHECK
# failed: more than 64 locks tracked for one thread); data races are still detected.
TSAN_TESTS ?= mist_server_tests
test-tsan:
	@$(INSTALL_DEPS) build test fuzz
	@cmake -S . -B $(TSAN_DIR) -DCMAKE_BUILD_TYPE=Release -DMIST_SANITIZE_THREAD=ON > $(TSAN_DIR).configure.log 2>&1 || (cat $(TSAN_DIR).configure.log; exit 1)
	@cmake --build $(TSAN_DIR) -j $(JOBS) --target mist $(TSAN_TESTS)
	@rm -rf $(TSAN_DIR)/sanitizer-logs && mkdir -p $(TSAN_DIR)/sanitizer-logs
	@cd $(TSAN_DIR) && \
	  TSAN_OPTIONS=$(SANITIZER_COMMON):detect_deadlocks=0:history_size=7:suppressions=$(CURDIR)/tests/sanitizers/tsan.supp:log_path=$(CURDIR)/$(TSAN_DIR)/sanitizer-logs/tsan \
	  ctest --output-on-failure -j $(JOBS) --timeout 1800 -L 'server'; \
	  rc=$$?; bash $(CURDIR)/scripts/check-sanitizer-logs $(CURDIR)/$(TSAN_DIR)/sanitizer-logs && exit $$rc

# libFuzzer targets (clang), each run for FUZZ_SECONDS on a copy of its seed corpus.
fuzz-build:
	@$(INSTALL_DEPS) build fuzz
	@cmake -S . -B $(FUZZ_DIR) -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++ -DMIST_BUILD_TESTS=OFF -DMIST_BUILD_BENCHMARKS=OFF -DMIST_BUILD_FUZZERS=ON > $(FUZZ_DIR).configure.log 2>&1 || (cat $(FUZZ_DIR).configure.log; exit 1)
	@cmake --build $(FUZZ_DIR) -j $(JOBS) --target mist_fuzzers
fuzz: fuzz-build
	@bash tests/fuzz/run-fuzzers $(FUZZ_DIR) $(FUZZ_SECONDS)

format:
	@clang-format -i $$(git ls-files '*.h' '*.cpp')

clean:
	@rm -rf $(BUILD_DIR) $(BUILD_DIR).configure.log $(SERVE_DIR) $(SERVE_DIR).configure.log
