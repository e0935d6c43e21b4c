find_package(GTest REQUIRED)
include(GoogleTest)

# Test files are grouped by their suffix, one executable and one ctest label per group:
#   *_test.cpp        fast unit tests                    (label fast)
#   *_stat_test.cpp   chi-square and other statistics    (label statistical)
#   *_image_test.cpp  whole renders against references   (label image)
#   tests/app/*       the real mist binary               (label cli)
#   tests/server/*    the real mist serve over HTTP      (label server), except
#   tests/server/requests/* and tests/server/units/*, unit tests of the request bodies, the
#   work units and the store, grouped by suffix as above
#   tests/stress/*    numerical stress and bad input     (label stress)
#   tests/farm/*      the farm on a real PostgreSQL server (label farm); tests/farm/support/*.cpp
#                     is its fixture (a throwaway server per test, tests/farm/support/pg_server.h)
file(GLOB_RECURSE MIST_ALL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
file(GLOB_RECURSE MIST_SUPPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
file(GLOB MIST_SERVER_TEST_HELPERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/server/*.cpp)
list(FILTER MIST_SERVER_TEST_HELPERS EXCLUDE REGEX "_test\\.cpp$")
file(GLOB_RECURSE MIST_STRESS_TEST_HELPERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stress/*.cpp)
list(FILTER MIST_STRESS_TEST_HELPERS EXCLUDE REGEX "_test\\.cpp$")
file(GLOB_RECURSE MIST_FARM_TEST_HELPERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/farm/support/*.cpp)
set(MIST_FAST_TESTS "")
set(MIST_STAT_TESTS "")
set(MIST_IMAGE_TESTS "")
set(MIST_CLI_TESTS "")
set(MIST_SERVER_TESTS "")
set(MIST_STRESS_TESTS "")
set(MIST_FARM_TESTS "")
foreach(f ${MIST_ALL_TESTS})
  if(f MATCHES "/tests/app/")
    list(APPEND MIST_CLI_TESTS ${f})
  elseif(f MATCHES "/tests/server/" AND NOT f MATCHES "/tests/server/(requests|units)/")
    list(APPEND MIST_SERVER_TESTS ${f})
  elseif(f MATCHES "/tests/stress/")
    list(APPEND MIST_STRESS_TESTS ${f})
  elseif(f MATCHES "/tests/farm/")
    list(APPEND MIST_FARM_TESTS ${f})
  elseif(f MATCHES "_stat_test\\.cpp$")
    list(APPEND MIST_STAT_TESTS ${f})
  elseif(f MATCHES "_image_test\\.cpp$")
    list(APPEND MIST_IMAGE_TESTS ${f})
  else()
    list(APPEND MIST_FAST_TESTS ${f})
  endif()
endforeach()

add_library(mist_test_support STATIC ${MIST_SUPPORT_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/support/test_paths.h)
target_link_libraries(mist_test_support PUBLIC mist_server GTest::gtest)
target_include_directories(mist_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(mist_test_support PUBLIC
  MIST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MIST_TEST_OUTPUT_DIR="${CMAKE_BINARY_DIR}/test-output")
set_target_properties(mist_test_support PROPERTIES LINKER_LANGUAGE CXX)

# mist_test_executable(name label [TIMEOUT seconds] sources...): TIMEOUT is each test's own
# limit (ctest's --timeout otherwise).
function(mist_test_executable name label)
  cmake_parse_arguments(PARSE_ARGV 2 ARG "" "TIMEOUT" "")
  if(ARG_UNPARSED_ARGUMENTS)
    add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
    target_link_libraries(${name} PRIVATE mist_test_support GTest::gtest_main)
    set(properties LABELS ${label})
    if(ARG_TIMEOUT)
      list(APPEND properties TIMEOUT ${ARG_TIMEOUT})
    endif()
    gtest_discover_tests(${name} PROPERTIES ${properties} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

mist_test_executable(mist_fast_tests fast ${MIST_FAST_TESTS})
mist_test_executable(mist_statistical_tests statistical ${MIST_STAT_TESTS})
mist_test_executable(mist_image_tests image ${MIST_IMAGE_TESTS})
mist_test_executable(mist_cli_tests cli ${MIST_CLI_TESTS})
mist_test_executable(mist_server_tests server ${MIST_SERVER_TESTS} ${MIST_SERVER_TEST_HELPERS}
                     ${CMAKE_CURRENT_SOURCE_DIR}/farm/support/pg_server.cpp)
# The same HTTP suite against the farm's PostgreSQL store (each server its own PostgreSQL server):
# ctest names pg:..., label farm. Tests of the embedded store's own mechanisms (its data folder's
# lock, its disk faults, its restart recovery) skip themselves there; tests/farm/ holds their
# farm counterparts.
if(TARGET mist_server_tests)
  gtest_discover_tests(mist_server_tests TEST_PREFIX "pg:"
                       PROPERTIES LABELS farm ENVIRONMENT MIST_TEST_STORE=postgresql
                       DISCOVERY_TIMEOUT 60)
endif()
mist_test_executable(mist_stress_tests stress ${MIST_STRESS_TESTS} ${MIST_STRESS_TEST_HELPERS})
# Each test starts its own PostgreSQL server (own folder, socket and port: they run in
# parallel) and, for the farm's own tests, real mist serve and mist worker processes.
mist_test_executable(mist_farm_tests farm TIMEOUT 120 ${MIST_FARM_TESTS} ${MIST_FARM_TEST_HELPERS}
                     ${MIST_SERVER_TEST_HELPERS})
# The stress suite runs the real binary for a few bad-input cases.
foreach(t mist_cli_tests mist_server_tests mist_stress_tests mist_farm_tests)
  if(TARGET ${t})
    add_dependencies(${t} mist)
    target_compile_definitions(${t} PRIVATE MIST_BINARY="$<TARGET_FILE:mist>")
  endif()
endforeach()
foreach(t mist_server_tests mist_farm_tests)
  if(TARGET ${t})
    target_link_libraries(${t} PRIVATE PkgConfig::HTTPLIB)
  endif()
endforeach()

# Script tests: the layers' include direction (app -> server -> compare -> formats -> renderer)
# with the check's own negative control (planted violations in a scratch tree must each be
# found), and the settings documentation against the schema.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME layering COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check-layering
                                 ${PROJECT_SOURCE_DIR})
  add_test(NAME layering_self_test
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check-layering --self-test)
  set_tests_properties(layering layering_self_test PROPERTIES LABELS fast)
  # docs/settings.md's table is generated from formats/schema/settings.schema.json (which
  # schema_test checks against the code's settings table): the three agree or a test fails.
  add_test(NAME settings_doc COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/settings-doc
                                     --check ${PROJECT_SOURCE_DIR})
  set_tests_properties(settings_doc PROPERTIES LABELS fast)
endif()

# bench/cycles: the Blender Cycles exporter, EXR reader and scale check (Python 3 standard
# library; Blender itself is not needed). Runs the real mist binary for `mist convert`.
if(Python3_Interpreter_FOUND)
  add_test(NAME cycles_exporter
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/bench/cycles/test_export.py
                   --mist $<TARGET_FILE:mist>)
  set_tests_properties(cycles_exporter PROPERTIES LABELS fast)
endif()
