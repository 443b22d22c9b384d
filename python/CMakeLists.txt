# The `molten` Python module (pybind11), built against Debian's /usr/bin/python3 so that Blender 3.4
# (which embeds the same Python 3.11) can import it; and its pytest suite.
set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python the module is built for (Blender's)")
find_package(Python 3.11 COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 CONFIG QUIET)

if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(WARNING "molten Python module not built: needs pybind11-dev and python3-dev for ${Python_EXECUTABLE} "
                  "(scripts/setup.sh installs them; -DMOLTEN_WITH_PYTHON=OFF silences this)")
  if(MOLTEN_BUILD_TESTS)
    # A build that should have the module fails this test instead of silently skipping the suite.
    add_test(NAME python.module_built COMMAND ${CMAKE_COMMAND} -E false)
    set_tests_properties(python.module_built PROPERTIES LABELS python)
  endif()
  return()
endif()

# NO_EXTRAS: no -flto link (pybind11 adds one by default; it costs minutes on 2 cores for no
# measurable gain: the hot loops live in the static libraries, which are not LTO-built).
pybind11_add_module(molten_python MODULE NO_EXTRAS molten_module.cpp scene_binding.cpp simulation_binding.cpp field_binding.cpp cache_binding.cpp)
set_target_properties(molten_python PROPERTIES OUTPUT_NAME molten LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(molten_python PRIVATE molten_pipeline fmt::fmt)
target_compile_definitions(molten_python PRIVATE MOLTEN_VERSION="${PROJECT_VERSION}")
set(MOLTEN_PYTHON_MODULE_DIR ${PROJECT_BINARY_DIR}/python PARENT_SCOPE)

if(MOLTEN_BUILD_TESTS)
  # C++ reference values for the field test: the C ABI (include/molten/field.h) on arrays from a file.
  add_executable(field_reference ${PROJECT_SOURCE_DIR}/tests/python/field_reference.cpp)
  target_link_libraries(field_reference PRIVATE molten_capi)
  add_test(NAME python.pytest
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python)
  set_tests_properties(python.pytest PROPERTIES LABELS python TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;MOLTEN_BINARY=$<TARGET_FILE:molten>;MOLTEN_FIELD_REFERENCE=$<TARGET_FILE:field_reference>;MOLTEN_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
