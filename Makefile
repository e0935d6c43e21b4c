# mist: the two commands of the README are `make serve` and `make test`; both install what is
# missing (scripts/install-deps), configure and build Release first.
BUILD_DIR ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=
SCENE ?= scenes/cornell_box.test
OUT ?=

.PHONY: all deps configure build mist test test-fast serve render format clean

all: build

deps:
	@bash scripts/install-deps

configure: deps
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) $(CMAKE_FLAGS) > $(BUILD_DIR).configure.log 2>&1 || (cat $(BUILD_DIR).configure.log; exit 1)

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS) --timeout 900

# Unit tests only (seconds), for the edit-compile loop.
test-fast: build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS) -L fast

# Only the mist executable (not the tests): what `serve` and `render` need.
mist: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS) --target mist

# Render one scene: make render SCENE=scenes/cornell_box.test [OUT=cornell_box.exr]
render: mist
	@./$(BUILD_DIR)/mist render $(SCENE) $(if $(OUT),-o $(OUT),)

# The render server on 127.0.0.1:8080 with the embedded job store in ./var.
serve: mist
	@./$(BUILD_DIR)/mist serve --host 127.0.0.1 --port 8080 --data var --scenes scenes

format:
	@clang-format -i $$(git ls-files '*.h' '*.cpp')

clean:
	@rm -rf $(BUILD_DIR) $(BUILD_DIR).configure.log
