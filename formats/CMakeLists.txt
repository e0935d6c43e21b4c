# mist_formats: what users write and read: diagnostics, JSON reading helpers, the course's .test
# reader, mist JSON (reader, writer, schema/), OBJ meshes, settings (every default in one table),
# scene loading and render stats. Exceptions carrying located diagnostics start here.
file(GLOB MIST_FORMATS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mist_formats STATIC ${MIST_FORMATS_SOURCES})
target_link_libraries(mist_formats PUBLIC mist_renderer nlohmann_json::nlohmann_json
                                   PRIVATE PkgConfig::TINYOBJ)
