# ROS tests (MAVTRACK_ROS=ON): the bag library's unit tests and the end-to-end test against a
# real roscore (own port, stopped by PID, bounded time).
file(GLOB ros_test_sources CONFIGURE_DEPENDS *.cpp)
add_executable(ros_test ${ros_test_sources})
target_link_libraries(ros_test PRIVATE mavtrack_ros GTest::gtest_main GTest::gmock)
target_compile_definitions(ros_test PRIVATE
  MAVTRACK_SHARED_DIR="${MAVTRACK_SHARED_DIR}"
  MAVTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MAVTRACK_CLI="$<TARGET_FILE:mavtrack>")
add_dependencies(ros_test mavtrack)
gtest_discover_tests(ros_test DISCOVERY_TIMEOUT 60)
