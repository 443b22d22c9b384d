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
