cmake_minimum_required(VERSION 3.25)
project(molten VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(MOLTEN_WITH_TBB "Parallel loops over oneTBB (serial fallback when OFF)" ON)
option(MOLTEN_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(MOLTEN_BUILD_BENCH "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
# python/blender (issue 8)
option(MOLTEN_WITH_PYTHON "Build the molten Python module (pybind11, for /usr/bin/python3 and Blender)" ON)
option(MOLTEN_BLENDER_TESTS "Test the Blender add-on headless (needs the blender package)" ON)
option(MOLTEN_WITH_OPENVDB "Surface meshes and VDB caches over OpenVDB (libopenvdb-dev)" ON)
option(MOLTEN_LIBFUZZER "Also build the libFuzzer scene-parser target (clang only; scripts/fuzz.sh)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

find_package(Threads REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)  # CRC-32 of checkpoints (sim/checkpoint.cpp)
if(MOLTEN_WITH_TBB)
  find_package(TBB CONFIG REQUIRED)
endif()

add_compile_options(-Wall -Wextra -Wpedantic)

# One library per layer; dependencies point one way: core <- models <- scene/io/render <- pipeline.
function(molten_layer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  if(ARG_SOURCES)
    add_library(${name} STATIC ${ARG_SOURCES})
    target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/include)
    target_link_libraries(${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  else()  # a layer with headers only (so far)
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/include)
    target_link_libraries(${name} INTERFACE ${ARG_DEPS})
  endif()
endfunction()

file(GLOB CORE_SOURCES CONFIGURE_DEPENDS src/core/*.cpp)
molten_layer(molten_core SOURCES ${CORE_SOURCES} DEPS Threads::Threads)
if(MOLTEN_WITH_TBB)
  target_compile_definitions(molten_core PRIVATE MOLTEN_WITH_TBB)
  target_link_libraries(molten_core PRIVATE TBB::tbb)
endif()

file(GLOB MATERIAL_SOURCES CONFIGURE_DEPENDS src/material/*.cpp)
file(GLOB MODEL_SOURCES CONFIGURE_DEPENDS src/models/*.cpp)
molten_layer(molten_models SOURCES ${MODEL_SOURCES} ${MATERIAL_SOURCES} DEPS molten_core)

# The edge: the seed field's C ABI (include/molten/field.h) over the models layer.
molten_layer(molten_capi SOURCES src/capi/field_c_api.cpp DEPS molten_models)

file(GLOB IO_SOURCES CONFIGURE_DEPENDS src/io/*.cpp)
molten_layer(molten_io SOURCES ${IO_SOURCES} DEPS molten_core nlohmann_json::nlohmann_json PRIVATE_DEPS fmt::fmt)

file(GLOB SCENE_SOURCES CONFIGURE_DEPENDS src/scene/*.cpp)
molten_layer(molten_scene SOURCES ${SCENE_SOURCES} DEPS molten_models molten_io nlohmann_json::nlohmann_json
             PRIVATE_DEPS fmt::fmt PNG::PNG)  # PNG: 16-bit height maps
# thermal: where the material presets live (overridable at run time by $MOLTEN_MATERIALS_DIR)
target_compile_definitions(molten_scene PRIVATE MOLTEN_MATERIALS_DIR="${PROJECT_SOURCE_DIR}/materials")

# The runtime of a scene: Simulation, emitters, checkpoints (scene/ parses and validates).
file(GLOB SIM_SOURCES CONFIGURE_DEPENDS src/sim/*.cpp)
molten_layer(molten_sim SOURCES ${SIM_SOURCES} DEPS molten_scene PRIVATE_DEPS fmt::fmt ZLIB::ZLIB)

file(GLOB RENDER_SOURCES CONFIGURE_DEPENDS src/render/*.cpp)
molten_layer(molten_render SOURCES ${RENDER_SOURCES} DEPS molten_io PRIVATE_DEPS PNG::PNG fmt::fmt)

# OpenVDB: surface meshes and VDB point caches, confined to src/vdb (docs/meshing.md)
if(MOLTEN_WITH_OPENVDB)
  # Debian ships only a Find module, and OpenVDB needs Boost.Iostreams and zlib it does not pull in.
  list(APPEND CMAKE_MODULE_PATH "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB")
  find_package(OpenVDB 10 REQUIRED)
  # The plug-in libmolten_vdb.so, opened on the first VDB call (src/vdb/vdb_plugin.h): a run that
  # never meshes or writes VDB does not map OpenVDB.
  add_library(molten_vdb_plugin MODULE src/vdb/vdb_mesh.cpp src/vdb/vdb_points.cpp src/vdb/vdb_plugin.cpp)
  # Default visibility: OpenVDB's type registries compare typeinfo across libraries (a hidden
  # build crashes in createPointDataGrid); the static molten layers inside stay local.
  set_target_properties(molten_vdb_plugin PROPERTIES OUTPUT_NAME molten_vdb PREFIX lib
                        LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
  target_link_libraries(molten_vdb_plugin PRIVATE molten_io OpenVDB::openvdb fmt::fmt)
  target_link_options(molten_vdb_plugin PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined)
  molten_layer(molten_vdb SOURCES src/vdb/vdb_loader.cpp DEPS molten_io PRIVATE_DEPS fmt::fmt ${CMAKE_DL_LIBS})
  target_compile_definitions(molten_vdb PRIVATE MOLTEN_VDB_PLUGIN_BUILD_PATH="$<TARGET_FILE:molten_vdb_plugin>")
  add_dependencies(molten_vdb molten_vdb_plugin)
else()
  molten_layer(molten_vdb SOURCES src/vdb/vdb_disabled.cpp DEPS molten_io PRIVATE_DEPS fmt::fmt)
endif()

file(GLOB PIPELINE_SOURCES CONFIGURE_DEPENDS src/pipeline/*.cpp)
molten_layer(molten_pipeline SOURCES ${PIPELINE_SOURCES}
             DEPS molten_sim molten_scene molten_io molten_render molten_vdb PRIVATE_DEPS fmt::fmt nlohmann_json::nlohmann_json)
target_compile_definitions(molten_pipeline PRIVATE MOLTEN_VERSION="${PROJECT_VERSION}")

add_executable(molten apps/molten/main.cpp apps/molten/wedge_command.cpp)
target_link_libraries(molten PRIVATE molten_pipeline CLI11::CLI11 fmt::fmt)

if(MOLTEN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MOLTEN_BUILD_BENCH)
  add_subdirectory(bench)
endif()
# python/blender (issue 8)
if(MOLTEN_WITH_PYTHON)
  add_subdirectory(python)
  add_subdirectory(blender)
endif()
