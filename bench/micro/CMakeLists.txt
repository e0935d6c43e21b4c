# Google Benchmark micro benchmarks of the renderer's hot functions (samplers, lights, BSDFs).
# Benchmarks, not tests: nothing here asserts a time. Run: build/mist_microbench
find_package(benchmark REQUIRED)
file(GLOB MIST_MICROBENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
add_executable(mist_microbench ${MIST_MICROBENCH_SOURCES})
target_link_libraries(mist_microbench PRIVATE mist_renderer benchmark::benchmark_main)
set_target_properties(mist_microbench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
