cmake_minimum_required(VERSION 3.20)
project(mist VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MIST_BUILD_TESTS "Build the test suite" ON)
option(MIST_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MIST_SANITIZE_THREAD "Build with ThreadSanitizer" OFF)
option(MIST_BUILD_FUZZERS "Build the libFuzzer targets of tests/fuzz (clang only)" OFF)
option(MIST_BUILD_BENCHMARKS "Build the micro benchmarks of bench/micro and the ray shim of bench/embree-pathtracer" ON)

add_compile_options(-Wall -Wextra -Wswitch)
# GCC 12 reports false -Wrestrict positives inside libstdc++'s std::string operator+ at -O2
# and above (GCC bug 105329, fixed in GCC 13).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
endif()
# Sanitizer builds keep line tables (-g1) so reports name file:line. -fno-sanitize-recover makes
# undefined behaviour abort the test instead of printing a line nobody reads.
if(MIST_SANITIZE OR MIST_BUILD_FUZZERS)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g1)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
  # GCC documents that -fsanitize=address can cause false -Wmaybe-uninitialized warnings; GCC 12
  # gives them inside libstdc++'s <regex> (tests/server/jobs_api_test.cpp).
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
endif()
if(MIST_SANITIZE_THREAD)
  if(MIST_SANITIZE OR MIST_BUILD_FUZZERS)
    message(FATAL_ERROR "MIST_SANITIZE_THREAD cannot be combined with AddressSanitizer")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -g1)
  add_link_options(-fsanitize=thread)
endif()
if(MIST_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MIST_BUILD_FUZZERS needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage instrumentation for every mist library; the fuzz targets link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(PkgConfig REQUIRED)
find_package(embree 3.13 REQUIRED)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
# Debian's OpenImageIO CMake config points at a missing opencv4 include folder: use pkg-config.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(CLI11 REQUIRED IMPORTED_TARGET CLI11)
pkg_check_modules(TINYOBJ REQUIRED IMPORTED_TARGET tinyobjloader)
# Debian's cpp-httplib has no CMake config: use pkg-config.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
find_package(spdlog REQUIRED)

# One folder per layer, each a static library; dependencies point one way, so the linker
# refuses a call against the grain (docs/architecture.md):
#   app (the mist executable) -> server -> compare -> formats -> renderer
add_subdirectory(renderer)
add_subdirectory(formats)
add_subdirectory(compare)
add_subdirectory(server)
add_subdirectory(app)

if(MIST_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MIST_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
if(MIST_BUILD_BENCHMARKS)
  add_subdirectory(bench/micro)
  if(NOT MIST_SANITIZE AND NOT MIST_SANITIZE_THREAD AND NOT MIST_BUILD_FUZZERS)
    add_subdirectory(bench/embree-pathtracer)
    add_subdirectory(bench/farm)
    # The wavefront probe compares the wavefront kernel with mist's own (x86-64 with AVX2 only).
    if(MIST_HAS_WAVEFRONT_KERNEL)
      add_subdirectory(bench/wavefront)
    endif()
  endif()
endif()
