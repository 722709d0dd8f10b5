# mavtrack_ros: ROS 1 bags (rosbag_storage, no roscore needed), Livox CustomMsg and the tracker's
# output messages. Optional (MAVTRACK_ROS); the core and io libraries never include ROS headers.
# Debian's catkin-generated package configs provide <pkg>_INCLUDE_DIRS/_LIBRARIES, no targets.
# The message packages are header-only (in /usr/include); their configs pull in catkin's message
# generators, so only the libraries are looked up.
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python for the catkin package configs")
set(mavtrack_ros_packages roscpp rosbag_storage roscpp_serialization rostime cpp_common topic_tools)
set(MAVTRACK_ROS_INCLUDE_DIRS "")
set(MAVTRACK_ROS_LIBRARIES "")
foreach(pkg ${mavtrack_ros_packages})
  find_package(${pkg} REQUIRED)
  list(APPEND MAVTRACK_ROS_INCLUDE_DIRS ${${pkg}_INCLUDE_DIRS})
  list(APPEND MAVTRACK_ROS_LIBRARIES ${${pkg}_LIBRARIES})
endforeach()
list(REMOVE_DUPLICATES MAVTRACK_ROS_INCLUDE_DIRS)
set(MAVTRACK_ROS_INCLUDE_DIRS ${MAVTRACK_ROS_INCLUDE_DIRS} PARENT_SCOPE)
set(MAVTRACK_ROS_LIBRARIES ${MAVTRACK_ROS_LIBRARIES} PARENT_SCOPE)

# The generated ROS 1 message headers use std::allocator<void>::rebind (removed in C++20): the
# translation units that include them are C++17 and see only bridge.hpp from the rest.
add_library(mavtrack_ros_bridge STATIC bag_bridge.cpp track_msgs.cpp)
set_target_properties(mavtrack_ros_bridge PROPERTIES CXX_STANDARD 17 POSITION_INDEPENDENT_CODE ON)
target_include_directories(mavtrack_ros_bridge PUBLIC ${PROJECT_SOURCE_DIR}/cpp)
# ROS headers are system headers: their warnings are not ours.
target_include_directories(mavtrack_ros_bridge SYSTEM PUBLIC ${MAVTRACK_ROS_INCLUDE_DIRS})
target_link_libraries(mavtrack_ros_bridge PUBLIC ${MAVTRACK_ROS_LIBRARIES})

find_package(fmt REQUIRED)
add_library(mavtrack_ros bag_recording.cpp bag_scan.cpp livox_custom_msg.cpp point_cloud2.cpp track_bag.cpp)
# bag_recording.hpp gives the recording (io) and its ground truth (a sim Trajectory).
target_link_libraries(mavtrack_ros PUBLIC mavtrack_io mavtrack_sim mavtrack_tracker PRIVATE mavtrack_ros_bridge fmt::fmt)
target_compile_definitions(mavtrack_ros PUBLIC MAVTRACK_HAVE_ROS)
add_library(mavtrack::ros ALIAS mavtrack_ros)
