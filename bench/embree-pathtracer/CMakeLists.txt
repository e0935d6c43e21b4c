# The ray-counting LD_PRELOAD library of bench/embree-pathtracer (see its README). It resolves
# Embree's functions in the renderer it is loaded into (dlsym RTLD_NEXT), so it links no Embree
# itself, only Embree's headers. Not built in sanitizer builds: a preloaded library cannot come
# before the sanitizer runtime.
add_library(mist_ray_shim MODULE ray_shim.cpp)
target_include_directories(mist_ray_shim PRIVATE
                           $<TARGET_PROPERTY:embree,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(mist_ray_shim PRIVATE ${CMAKE_DL_LIBS})
set_target_properties(mist_ray_shim PROPERTIES PREFIX "" OUTPUT_NAME "ray_shim"
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/embree-pathtracer)

# The exporter and the shim, tested against the real mist binary (Embree's tutorial is optional).
if(MIST_BUILD_TESTS)
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_Interpreter_FOUND)
    add_test(NAME embree_pathtracer_bench
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_export.py
                     --mist $<TARGET_FILE:mist> --shim $<TARGET_FILE:mist_ray_shim>)
    set_tests_properties(embree_pathtracer_bench PROPERTIES LABELS fast)
  endif()
endif()
