# mavtrack_core: the algorithms (core types, simulator, tracker, evaluation). Eigen and std only:
# no ROS, no PCL, no file formats.
file(GLOB core_sources CONFIGURE_DEPENDS core/*.cpp sim/*.cpp tracker/*.cpp eval/*.cpp)
add_library(mavtrack_core ${core_sources})
target_include_directories(mavtrack_core PUBLIC ${PROJECT_SOURCE_DIR}/cpp)
target_link_libraries(mavtrack_core PUBLIC Eigen3::Eigen)

# mavtrack_io: file formats and configuration files on top of the core.
file(GLOB io_sources CONFIGURE_DEPENDS io/*.cpp)
add_library(mavtrack_io ${io_sources})
target_link_libraries(mavtrack_io PUBLIC mavtrack_core yaml-cpp nlohmann_json::nlohmann_json fmt::fmt)
