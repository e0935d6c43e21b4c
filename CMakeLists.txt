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

# ---- renderer: the library that is most of mist. Never sees JSON, HTTP or SQL. ----
file(GLOB_RECURSE MIST_RENDERER_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/renderer/*.cpp)
# The wavefront kernel is AVX2 and FMA code: that file, and lane_probes.cpp that calls its lane
# functions for the tests, are compiled for them, on x86-64 compilers that take the flags;
# wavefront_render.cpp checks the CPU before it calls the kernel (and the tests before the
# probes). Without them lane_probes.cpp compiles to stubs that return false.
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag("-mavx2 -mfma" MIST_COMPILER_HAS_AVX2)
set(MIST_WAVEFRONT_KERNEL ${PROJECT_SOURCE_DIR}/renderer/wavefront/wavefront_kernel.cpp)
set(MIST_WAVEFRONT_PROBES ${PROJECT_SOURCE_DIR}/renderer/wavefront/lane_probes.cpp)
if(MIST_COMPILER_HAS_AVX2 AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  set(MIST_HAS_WAVEFRONT_KERNEL ON)
  set_source_files_properties(${MIST_WAVEFRONT_KERNEL} ${MIST_WAVEFRONT_PROBES}
                              PROPERTIES COMPILE_OPTIONS "-O3;-mavx2;-mfma")
else()
  set(MIST_HAS_WAVEFRONT_KERNEL OFF)
  list(REMOVE_ITEM MIST_RENDERER_SOURCES ${MIST_WAVEFRONT_KERNEL})
endif()
add_library(mist_renderer STATIC ${MIST_RENDERER_SOURCES})
target_include_directories(mist_renderer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mist_renderer PUBLIC embree TBB::tbb PkgConfig::OIIO Threads::Threads)
if(MIST_HAS_WAVEFRONT_KERNEL)
  target_compile_definitions(mist_renderer PRIVATE MIST_HAS_WAVEFRONT_KERNEL=1)
endif()

# ---- api: scene and settings formats, validation (shared by CLI and server). ----
file(GLOB_RECURSE MIST_API_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/api/*.cpp)
add_library(mist_api STATIC ${MIST_API_SOURCES})
target_link_libraries(mist_api PUBLIC mist_renderer nlohmann_json::nlohmann_json PRIVATE PkgConfig::TINYOBJ)

# ---- the mist executable: subcommands over api/ and renderer/. ----
file(GLOB_RECURSE MIST_SERVER_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/server/*.cpp)
# The JSON Schemas are compiled in, so /v1/schema works wherever the binary runs.
file(READ ${PROJECT_SOURCE_DIR}/api/schema/scene.schema.json MIST_SCENE_SCHEMA)
file(READ ${PROJECT_SOURCE_DIR}/api/schema/settings.schema.json MIST_SETTINGS_SCHEMA)
configure_file(${PROJECT_SOURCE_DIR}/server/schemas.cpp.in ${PROJECT_BINARY_DIR}/generated/schemas.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/api/schema/scene.schema.json ${PROJECT_SOURCE_DIR}/api/schema/settings.schema.json)
add_executable(mist ${MIST_SERVER_SOURCES} ${PROJECT_BINARY_DIR}/generated/schemas.cpp)
target_link_libraries(mist PRIVATE mist_api PkgConfig::CLI11 PkgConfig::HTTPLIB PkgConfig::SQLITE3 spdlog::spdlog)
target_compile_definitions(mist PRIVATE MIST_VERSION="${PROJECT_VERSION}")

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
    # The wavefront probe compares the wavefront kernel with mist's own (x86-64 with AVX2 only).
    if(MIST_HAS_WAVEFRONT_KERNEL)
      add_subdirectory(bench/wavefront)
    endif()
  endif()
endif()
