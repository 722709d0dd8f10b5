# mavtrack_node: the tracker as a ROS 1 node (docs/ROS.md). The roscpp side (node_ros.cpp) is C++17
# like the bag bridge; the tracker side is C++20.
add_library(mavtrack_node_ros STATIC node_ros.cpp)
set_target_properties(mavtrack_node_ros PROPERTIES CXX_STANDARD 17)
target_link_libraries(mavtrack_node_ros PUBLIC mavtrack_ros_bridge)

find_package(fmt REQUIRED)
add_executable(mavtrack_node mavtrack_node.cpp)
target_link_libraries(mavtrack_node PRIVATE mavtrack_ros mavtrack_node_ros fmt::fmt)

# roslaunch finds nodes through a package: the build's ros/ directory is one.
configure_file(package.xml.in ${CMAKE_CURRENT_BINARY_DIR}/package.xml @ONLY)
