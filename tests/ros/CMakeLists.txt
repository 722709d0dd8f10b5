# ROS tests (MAVTRACK_ROS=ON): the bag library's unit tests, the command line with bags and the
# end-to-end test against a real roscore (own port, stopped by PID, bounded time).
function(mavtrack_add_ros_gtest name labels)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE mavtrack_ros mavtrack_eval GTest::gtest_main GTest::gmock)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    MAVTRACK_SHARED_DIR="${MAVTRACK_SHARED_DIR}"
    MAVTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MAVTRACK_CLI="$<TARGET_FILE:mavtrack>")
  add_dependencies(${name} mavtrack)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${labels}")
endfunction()
mavtrack_add_ros_gtest(ros_test unit bag_recording_test.cpp messages_test.cpp)
mavtrack_add_ros_gtest(ros_cli_test e2e cli_bag_test.cpp)

# The node against a real roscore on its own port (about 15 s; every process stopped by PID).
add_test(NAME ros.roscore_node
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/roscore_test.sh $<TARGET_FILE:mavtrack> $<TARGET_FILE:mavtrack_node>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(ros.roscore_node PROPERTIES TIMEOUT 60 LABELS e2e)
add_dependencies(ros_test mavtrack_node)
