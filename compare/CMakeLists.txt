# mist_compare: renders one scene under several strategies and measures them: the comparison
# engine, error metrics, checkpoints, references, report / grid / font / SVG / HTML outputs, and
# `mist bench` with its raw-throughput probe (Embree alone on mist's rays).
file(GLOB MIST_COMPARE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mist_compare STATIC ${MIST_COMPARE_SOURCES})
target_link_libraries(mist_compare PUBLIC mist_formats)
