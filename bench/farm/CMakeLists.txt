# The farm's coordination benchmark (bench/farm/README.md): claims and commits of units that
# render nothing, against a PostgreSQL store. A benchmark, not a test.
add_executable(mist_farm_bench ${CMAKE_CURRENT_SOURCE_DIR}/coordination_bench.cpp)
target_link_libraries(mist_farm_bench PRIVATE mist_server)
set_target_properties(mist_farm_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
