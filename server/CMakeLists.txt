# mist_server: the render server: HTTP server and routes/, request bodies (requests/), jobs by
# kind with their queue (jobs/), the SQLite job store, the PostgreSQL connection and data-folder
# lock (store/), metrics and the scene cache.
# Only this layer talks to PostgreSQL (libpq's C API, libpq-dev); pkg-config, as for SQLite.
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)
file(GLOB_RECURSE MIST_SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# The JSON Schemas are compiled in, so /v1/schema works wherever the binary runs.
set(MIST_SCHEMA_DIR ${PROJECT_SOURCE_DIR}/formats/schema)
file(READ ${MIST_SCHEMA_DIR}/scene.schema.json MIST_SCENE_SCHEMA)
file(READ ${MIST_SCHEMA_DIR}/settings.schema.json MIST_SETTINGS_SCHEMA)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/schemas.cpp.in ${PROJECT_BINARY_DIR}/generated/schemas.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${MIST_SCHEMA_DIR}/scene.schema.json ${MIST_SCHEMA_DIR}/settings.schema.json)
add_library(mist_server STATIC ${MIST_SERVER_SOURCES} ${PROJECT_BINARY_DIR}/generated/schemas.cpp)
target_link_libraries(mist_server PUBLIC mist_compare PkgConfig::HTTPLIB PkgConfig::SQLITE3
                                  spdlog::spdlog
                                  PRIVATE PkgConfig::LIBPQ)
target_compile_definitions(mist_server PRIVATE MIST_VERSION="${PROJECT_VERSION}")
