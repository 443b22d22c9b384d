find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB UNIT_TESTS CONFIGURE_DEPENDS unit/*.cpp)
file(GLOB PHYSICS_TESTS CONFIGURE_DEPENDS physics/*.cpp)
file(GLOB REGRESSION_TESTS CONFIGURE_DEPENDS regression/*.cpp)

foreach(tier unit physics regression)
  string(TOUPPER ${tier} TIER)
  if(${TIER}_TESTS)
    add_executable(test_${tier} ${${TIER}_TESTS})
    target_link_libraries(test_${tier} PRIVATE molten_pipeline GTest::gtest_main)
    target_compile_definitions(test_${tier} PRIVATE
      MOLTEN_SOURCE_DIR="${PROJECT_SOURCE_DIR}" MOLTEN_BINARY="$<TARGET_FILE:molten>")
    gtest_discover_tests(test_${tier} PROPERTIES LABELS ${tier} DISCOVERY_TIMEOUT 60)
  endif()
endforeach()

# OpenVDB: surface meshes and VDB point caches (tests/vdb; the points test reads with OpenVDB)
if(MOLTEN_WITH_OPENVDB)
  add_executable(test_vdb vdb/test_mesh.cpp vdb/test_vdb_points.cpp vdb/test_render_surface.cpp)
  target_link_libraries(test_vdb PRIVATE molten_pipeline OpenVDB::openvdb GTest::gtest_main)
  target_compile_definitions(test_vdb PRIVATE MOLTEN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(test_vdb PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
endif()

# seed field C ABI (include/molten/field.h), compiled as C99
add_executable(test_field_c c/test_field_api.c)
set_target_properties(test_field_c PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_link_libraries(test_field_c PRIVATE molten_capi m)
add_test(NAME field_c_api COMMAND test_field_c)
set_tests_properties(field_c_api PROPERTIES LABELS unit)

# Whole-program checks through the CLI, with an independent (Python, stdlib) PLY reader.
find_program(SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME regression.scenes_write_readable_caches
         COMMAND ${SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/regression/check_scenes.py $<TARGET_FILE:molten> ${PROJECT_SOURCE_DIR}/scenes)
add_test(NAME regression.bad_input_is_reported
         COMMAND ${SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/regression/check_bad_input.py $<TARGET_FILE:molten> ${PROJECT_SOURCE_DIR}/scenes)
add_test(NAME regression.main_job_lava_flow_meets_the_boulder_and_cools
         COMMAND ${SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/regression/check_lava_flow.py $<TARGET_FILE:molten> ${PROJECT_SOURCE_DIR}/scenes)
add_test(NAME regression.limits_and_cache_safety
         COMMAND ${SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/regression/check_limits.py $<TARGET_FILE:molten> ${PROJECT_SOURCE_DIR}/scenes)
set_tests_properties(regression.scenes_write_readable_caches regression.bad_input_is_reported
                     regression.limits_and_cache_safety regression.main_job_lava_flow_meets_the_boulder_and_cools
                     PROPERTIES LABELS regression)

# wedges (issue 20, docs/wedges.md): local runs and bad input; then a real single-node Slurm
add_test(NAME regression.wedge_local_runs_resumes_and_collects
         COMMAND ${SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/regression/check_wedge.py $<TARGET_FILE:molten> ${PROJECT_SOURCE_DIR})
add_test(NAME regression.wedge_slurm_array_on_a_local_cluster
         COMMAND ${SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/regression/check_wedge_slurm.py $<TARGET_FILE:molten> ${PROJECT_SOURCE_DIR})
set_tests_properties(regression.wedge_local_runs_resumes_and_collects regression.wedge_slurm_array_on_a_local_cluster
                     PROPERTIES LABELS regression TIMEOUT 120)
set_tests_properties(regression.wedge_slurm_array_on_a_local_cluster PROPERTIES SKIP_RETURN_CODE 77)

# terrain: the volcano demo follows the DEM's steepest descent (issue 7)
add_test(NAME regression.volcano_flow_follows_steepest_descent
         COMMAND ${SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/regression/check_volcano_flow.py $<TARGET_FILE:molten> ${PROJECT_SOURCE_DIR})
set_tests_properties(regression.volcano_flow_follows_steepest_descent PROPERTIES LABELS regression)

# issue 15: the physical shot (SPH + thermal + yield down the DEM) at s = 0.03, about 90 s
add_test(NAME regression.volcano_lava_sph_crusts_and_stops
         COMMAND ${SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/regression/check_volcano_lava_sph.py $<TARGET_FILE:molten> ${PROJECT_SOURCE_DIR})
set_tests_properties(regression.volcano_lava_sph_crusts_and_stops PROPERTIES LABELS regression)

# fuzzing (issue 17): the scene parser, the entry point of `molten validate` (docs/reliability.md)
# A deterministic mutation run (fixed seed and run count) from the shipped scenes, with values
# nested up to 1e5 levels deep (the parser refuses beyond 64).
add_executable(fuzz_scene_driver fuzz/fuzz_scene.cpp fuzz/mutation_driver.cpp)
target_link_libraries(fuzz_scene_driver PRIVATE molten_scene)
# A sanitizer build (scripts/sanitize.sh) runs the start of the same sequence: instrumented, the
# full count would dominate the job.
set(MOLTEN_FUZZ_RUNS 150000)
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=")
  set(MOLTEN_FUZZ_RUNS 15000)
endif()
add_test(NAME fuzz.scene_parser_bounded
         COMMAND fuzz_scene_driver --runs ${MOLTEN_FUZZ_RUNS} --seed 1 --max-depth 100000 --timeout 60
                 --crash-dir ${CMAKE_CURRENT_BINARY_DIR}/fuzz_findings
                 --min-accepted-permille 20 --min-messages 100
                 ${PROJECT_SOURCE_DIR}/scenes)
set_tests_properties(fuzz.scene_parser_bounded PROPERTIES LABELS fuzz TIMEOUT 600)
# The same target under libFuzzer: configure with clang and -DMOLTEN_LIBFUZZER=ON (scripts/fuzz.sh).
if(MOLTEN_LIBFUZZER)
  add_executable(fuzz_scene_libfuzzer fuzz/fuzz_scene.cpp)
  target_link_libraries(fuzz_scene_libfuzzer PRIVATE molten_scene)
  target_link_options(fuzz_scene_libfuzzer PRIVATE -fsanitize=fuzzer)
endif()
