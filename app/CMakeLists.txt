# The mist executable: main.cpp parses the command line, commands/ holds one thin file per
# subcommand over the libraries below. Written to the build folder's root (build/mist).
file(GLOB_RECURSE MIST_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(mist ${MIST_APP_SOURCES})
target_link_libraries(mist PRIVATE mist_server PkgConfig::CLI11)
target_compile_definitions(mist PRIVATE MIST_VERSION="${PROJECT_VERSION}")
set_target_properties(mist PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
