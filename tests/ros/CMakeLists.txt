# ROS tests (MAVTRACK_ROS=ON), label e2e: the bag library's tests, the command line with bags and
# the end-to-end test against a real roscore (own port, stopped by PID, bounded time).
file(GLOB ros_test_sources CONFIGURE_DEPENDS *.cpp)
add_executable(ros_test ${ros_test_sources})
target_link_libraries(ros_test PRIVATE mavtrack_ros mavtrack_eval GTest::gtest_main GTest::gmock)
target_include_directories(ros_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(ros_test PRIVATE
  MAVTRACK_SHARED_DIR="${MAVTRACK_SHARED_DIR}"
  MAVTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MAVTRACK_CLI="$<TARGET_FILE:mavtrack>")
add_dependencies(ros_test mavtrack)
gtest_discover_tests(ros_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS e2e)

# The node against a real roscore on its own port (about 15 s; every process stopped by PID).
add_test(NAME ros.roscore_node
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/roscore_test.sh $<TARGET_FILE:mavtrack> $<TARGET_FILE:mavtrack_node>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(ros.roscore_node PROPERTIES TIMEOUT 60 LABELS e2e)
add_dependencies(ros_test mavtrack_node)

# The node on what goes wrong live: no master, the sensor mounting, lost messages, a lost track,
# a silent topic (about 60 s; every process stopped by PID).
add_test(NAME ros.node_reliability
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/node_reliability_test.sh $<TARGET_FILE:mavtrack>
                 $<TARGET_FILE:mavtrack_node> ${PROJECT_SOURCE_DIR})
set_tests_properties(ros.node_reliability PROPERTIES TIMEOUT 240)
