# libFuzzer targets, one per reader (-DMAVTRACK_FUZZ=ON, clang; scripts/run-fuzzers.sh builds and
# runs them). The top-level CMakeLists.txt instruments every target for coverage and ASan+UBSan.
# Without the ROS build the ROS message decoders are compiled in directly (they need no ROS
# headers); the bag target needs -DMAVTRACK_ROS=ON.
find_package(fmt REQUIRED)
set(targets ply_recording pcd lvx recording scenario_yaml tracker_config_yaml trajectory_csv custom_msg point_cloud2)
if(TARGET mavtrack_ros)
  set(ros_lib mavtrack_ros)
  list(APPEND targets bag)
else()
  add_library(mavtrack_fuzz_ros_decoders STATIC ${PROJECT_SOURCE_DIR}/cpp/mavtrack/ros/livox_custom_msg.cpp
                                                ${PROJECT_SOURCE_DIR}/cpp/mavtrack/ros/point_cloud2.cpp)
  target_link_libraries(mavtrack_fuzz_ros_decoders PUBLIC mavtrack_tracker PRIVATE fmt::fmt)
  set(ros_lib mavtrack_fuzz_ros_decoders)
endif()

add_custom_target(fuzzers)
foreach(name ${targets})
  add_executable(${name}_fuzz ${name}_fuzz.cpp)
  target_link_libraries(${name}_fuzz PRIVATE mavtrack_io ${ros_lib})
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzzers ${name}_fuzz)
endforeach()

# Seed corpus generator: `make_seeds fuzz/corpus .` rewrites fuzz/corpus with our own writers.
add_executable(make_seeds make_seeds.cpp)
target_link_libraries(make_seeds PRIVATE mavtrack_io mavtrack_sim ${ros_lib} fmt::fmt)
