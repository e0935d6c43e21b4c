# mist_renderer: the path tracer itself (math, sampling, materials, lights, Embree scene,
# integrators, film, render loops and the wavefront kernel). Never sees JSON, HTTP or SQL.
file(GLOB_RECURSE MIST_RENDERER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# The wavefront kernel is AVX2 and FMA code: that file, and lane_probes.cpp that calls its lane
# functions for the tests, are compiled for them, on x86-64 compilers that take the flags;
# wavefront_render.cpp checks the CPU before it calls the kernel (and the tests before the
# probes). Without them lane_probes.cpp compiles to stubs that return false.
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag("-mavx2 -mfma" MIST_COMPILER_HAS_AVX2)
set(MIST_WAVEFRONT_KERNEL ${CMAKE_CURRENT_SOURCE_DIR}/wavefront/wavefront_kernel.cpp)
set(MIST_WAVEFRONT_PROBES ${CMAKE_CURRENT_SOURCE_DIR}/wavefront/lane_probes.cpp)
if(MIST_COMPILER_HAS_AVX2 AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  set(MIST_HAS_WAVEFRONT_KERNEL ON PARENT_SCOPE)
  set(MIST_HAS_WAVEFRONT_KERNEL ON)
  set_source_files_properties(${MIST_WAVEFRONT_KERNEL} ${MIST_WAVEFRONT_PROBES}
                              PROPERTIES COMPILE_OPTIONS "-O3;-mavx2;-mfma")
else()
  set(MIST_HAS_WAVEFRONT_KERNEL OFF PARENT_SCOPE)
  set(MIST_HAS_WAVEFRONT_KERNEL OFF)
  list(REMOVE_ITEM MIST_RENDERER_SOURCES ${MIST_WAVEFRONT_KERNEL})
endif()
add_library(mist_renderer STATIC ${MIST_RENDERER_SOURCES})
target_include_directories(mist_renderer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mist_renderer PUBLIC embree TBB::tbb PkgConfig::OIIO Threads::Threads)
if(MIST_HAS_WAVEFRONT_KERNEL)
  target_compile_definitions(mist_renderer PRIVATE MIST_HAS_WAVEFRONT_KERNEL=1)
endif()
