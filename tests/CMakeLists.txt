# One GoogleTest executable per component: tests/<component>/*.cpp -> <component>_test. The e2e
# tests (every shipped scenario through whole runs) carry the label "slow": the sanitizer run
# leaves them out.
include(GoogleTest)
set(MAVTRACK_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Reference data (may be absent)")
foreach(component core sim io tracker eval cli e2e)
  file(GLOB sources CONFIGURE_DEPENDS ${component}/*.cpp)
  if(NOT sources)
    continue()
  endif()
  add_executable(${component}_test ${sources})
  target_link_libraries(${component}_test PRIVATE mavtrack_io GTest::gtest_main GTest::gmock)
  target_include_directories(${component}_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${component}_test PRIVATE
    MAVTRACK_SHARED_DIR="${MAVTRACK_SHARED_DIR}"
    MAVTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MAVTRACK_CLI="$<TARGET_FILE:mavtrack>")
  add_dependencies(${component}_test mavtrack)
  if(component STREQUAL "e2e")
    gtest_discover_tests(${component}_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS slow)
  else()
    gtest_discover_tests(${component}_test DISCOVERY_TIMEOUT 60)
  endif()
endforeach()

# The report test decodes the PNG screenshots of headless Chromium.
find_package(ZLIB REQUIRED)
target_link_libraries(cli_test PRIVATE ZLIB::ZLIB)

# Digests of every shipped scenario's evaluation (scripts/check-identical.sh).
add_executable(scenario_digest tools/scenario_digest.cpp)
target_include_directories(scenario_digest PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(scenario_digest PRIVATE mavtrack_io GTest::gtest)
