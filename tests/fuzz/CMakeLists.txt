# libFuzzer targets (configure with -DMIST_BUILD_FUZZERS=ON and clang; `make fuzz` does both and
# runs each target for FUZZ_SECONDS with tests/fuzz/run-fuzzers). Every library of the build is
# compiled with coverage instrumentation, ASan and UBSan (top-level CMakeLists.txt).

set(MIST_FUZZERS "")
function(mist_fuzzer name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE MIST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set(MIST_FUZZERS ${MIST_FUZZERS} ${name} PARENT_SCOPE)
endfunction()

mist_fuzzer(fuzz_cse168 cse168_fuzz.cpp mist_formats)
mist_fuzzer(fuzz_scene_json scene_json_fuzz.cpp mist_formats)
mist_fuzzer(fuzz_job_request job_request_fuzz.cpp mist_server)
mist_fuzzer(fuzz_http_routes http_routes_fuzz.cpp mist_server)
add_custom_target(mist_fuzzers DEPENDS ${MIST_FUZZERS})
