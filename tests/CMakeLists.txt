# One GoogleTest executable per component: tests/<component>/*.cpp -> <component>_test, and
# tests/<component>/*_e2e_test.cpp -> <component>_e2e_test. Every test carries one of two labels:
#   unit  fast component tests (`ctest -L unit`)
#   e2e   whole simulated flights, the command line, the report in a browser, ROS, the package
# The e2e tests of every shipped scenario through whole runs (OnePath) also carry "long": the
# sanitizer run (make asan) leaves them out.
include(GoogleTest)
find_package(fmt REQUIRED)
set(MAVTRACK_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Reference data (may be absent)")

function(mavtrack_add_gtest name labels)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE mavtrack_io mavtrack_eval fmt::fmt GTest::gtest_main GTest::gmock)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    MAVTRACK_SHARED_DIR="${MAVTRACK_SHARED_DIR}"
    MAVTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MAVTRACK_CLI="$<TARGET_FILE:mavtrack>")
  add_dependencies(${name} mavtrack)
  # The labels come from a CTest include file run after the discovered tests are defined:
  # gtest_discover_tests(PROPERTIES) takes one value per property, not a list.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_LIST ${name}_tests)
  set(labels_file ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake)
  file(WRITE ${labels_file} "if(${name}_tests)\n  set_tests_properties(\${${name}_tests} PROPERTIES LABELS \"${labels}\")\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${labels_file})
endfunction()

foreach(component core sim io tracker eval cli e2e)
  if(component STREQUAL "cli")
    set(labels e2e)
  elseif(component STREQUAL "e2e")
    set(labels e2e long)
  else()
    set(labels unit)
  endif()
  file(GLOB sources CONFIGURE_DEPENDS ${component}/*.cpp)
  set(e2e_sources ${sources})
  list(FILTER sources EXCLUDE REGEX "_e2e_test\\.cpp$")
  list(FILTER e2e_sources INCLUDE REGEX "_e2e_test\\.cpp$")
  if(sources)
    mavtrack_add_gtest(${component}_test "${labels}" ${sources})
  endif()
  if(e2e_sources)
    mavtrack_add_gtest(${component}_e2e_test e2e ${e2e_sources})
  endif()
endforeach()

# The report test decodes the PNG screenshots of headless Chromium.
find_package(ZLIB REQUIRED)
target_link_libraries(cli_test PRIVATE ZLIB::ZLIB)

# Digests of every shipped scenario's evaluation (scripts/check-identical.sh).
add_executable(scenario_digest tools/scenario_digest.cpp)
target_include_directories(scenario_digest PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(scenario_digest PRIVATE mavtrack_io mavtrack_eval GTest::gtest)

# The installed package, used from outside: installs this build into a temporary prefix, then
# builds and runs tests/consumer against it (with the link options of this build, so that it
# links the sanitizer runtimes of a sanitizer build).
get_directory_property(consumer_link_flags LINK_OPTIONS)
list(JOIN consumer_link_flags " " consumer_link_flags)
add_test(NAME package.consumer
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer
                 -DGENERATOR=${CMAKE_GENERATOR} -DCXX_COMPILER=${CMAKE_CXX_COMPILER} -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
                 -DLINK_FLAGS=${consumer_link_flags} -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(package.consumer PROPERTIES LABELS e2e TIMEOUT 300)
