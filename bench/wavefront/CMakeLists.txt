# The wavefront probe (see its README): mist's specialised path tracer against the wavefront
# kernel (renderer/wavefront/) on the scenes that kernel can render, both against Embree alone.
# A benchmark; make test runs it only on small renders, for its image comparison and its
# refusals (test_probe.py).
add_executable(mist_wavefront_probe wavefront_probe.cpp)
target_link_libraries(mist_wavefront_probe PRIVATE mist_compare)
set_target_properties(mist_wavefront_probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

if(MIST_BUILD_TESTS)
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_Interpreter_FOUND)
    add_test(NAME wavefront_probe
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_probe.py
                     --probe $<TARGET_FILE:mist_wavefront_probe>)
    set_tests_properties(wavefront_probe PROPERTIES LABELS fast SKIP_RETURN_CODE 77)
  endif()
endif()
