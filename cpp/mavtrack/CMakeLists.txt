# The algorithm libraries, Eigen and std only (no ROS, no PCL, no file formats):
#   mavtrack_tracker  core types and the tracker, with the loop that runs it on a point source
#   mavtrack_sim      the lidar simulator (scenarios, scan patterns, scenes, trajectories)
#   mavtrack_eval     evaluation of the tracker on simulated scenarios, and the studies
# and, in io/, mavtrack_io (file formats and configuration files). Each is available as
# mavtrack::<name> here and, installed, through find_package(mavtrack COMPONENTS ...).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

set(mavtrack_include_base ${PROJECT_SOURCE_DIR}/cpp)

add_library(mavtrack_tracker
  core/sensor_spec.cpp
  tracker/acquisition.cpp
  tracker/background_model.cpp
  tracker/density_model.cpp
  tracker/extraction.cpp
  tracker/fov_controller.cpp
  tracker/ground_plane.cpp
  tracker/guarded_tracker.cpp
  tracker/hermite_spline.cpp
  tracker/integration_policy.cpp
  tracker/kalman_filter.cpp
  tracker/lf_validation.cpp
  tracker/measurement_model.cpp
  tracker/odometry.cpp
  tracker/point_guard.cpp
  tracker/point_window.cpp
  tracker/prefilter.cpp
  tracker/run_tracker.cpp
  tracker/smoother.cpp
  tracker/streams.cpp
  tracker/track_state.cpp
  tracker/tracker.cpp
  tracker/tracker_config.cpp
  tracker/trajectory_validator.cpp)
target_sources(mavtrack_tracker PUBLIC FILE_SET HEADERS BASE_DIRS ${mavtrack_include_base} FILES
  core/error.hpp
  core/hermite.hpp
  core/point.hpp
  core/pose.hpp
  core/random.hpp
  core/sensor_spec.hpp
  tracker/acquisition.hpp
  tracker/background_model.hpp
  tracker/density_model.hpp
  tracker/extraction.hpp
  tracker/fov_controller.hpp
  tracker/ground_plane.hpp
  tracker/guarded_tracker.hpp
  tracker/hermite_spline.hpp
  tracker/integration_policy.hpp
  tracker/kalman_filter.hpp
  tracker/lf_validation.hpp
  tracker/measurement_model.hpp
  tracker/odometry.hpp
  tracker/point_guard.hpp
  tracker/point_window.hpp
  tracker/prefilter.hpp
  tracker/run_tracker.hpp
  tracker/sensor_noise.hpp
  tracker/smoother.hpp
  tracker/streams.hpp
  tracker/track_state.hpp
  tracker/tracker.hpp
  tracker/tracker_config.hpp
  tracker/trajectory_validator.hpp
  tracker/types.hpp)
target_link_libraries(mavtrack_tracker PUBLIC Eigen3::Eigen)

add_library(mavtrack_sim
  sim/revisit.cpp
  sim/scan_pattern.cpp
  sim/scene.cpp
  sim/simulator.cpp
  sim/trajectory.cpp)
target_sources(mavtrack_sim PUBLIC FILE_SET HEADERS BASE_DIRS ${mavtrack_include_base} FILES
  sim/revisit.hpp
  sim/scan_pattern.hpp
  sim/scenario.hpp
  sim/scene.hpp
  sim/simulator.hpp
  sim/trajectory.hpp)
target_link_libraries(mavtrack_sim PUBLIC mavtrack_tracker)  # the core types (point.hpp, sensor_spec.hpp)

add_library(mavtrack_eval
  eval/density_study.cpp
  eval/metrics.cpp
  eval/run.cpp
  eval/validation_study.cpp)
target_sources(mavtrack_eval PUBLIC FILE_SET HEADERS BASE_DIRS ${mavtrack_include_base} FILES
  eval/density_study.hpp
  eval/metrics.hpp
  eval/run.hpp
  eval/validation_study.hpp)
target_link_libraries(mavtrack_eval PUBLIC mavtrack_tracker mavtrack_sim)

foreach(lib tracker sim eval)
  target_compile_features(mavtrack_${lib} PUBLIC cxx_std_20)
  set_target_properties(mavtrack_${lib} PROPERTIES EXPORT_NAME ${lib})
  add_library(mavtrack::${lib} ALIAS mavtrack_${lib})
endforeach()

add_subdirectory(io)

# Installation: libraries, headers (include/mavtrack/...) and the package configuration, one
# export set per component (lib/cmake/mavtrack/mavtrack-<component>-targets.cmake).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(mavtrack_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/mavtrack)
foreach(lib tracker sim eval io)
  install(TARGETS mavtrack_${lib} EXPORT mavtrack-${lib}-targets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          FILE_SET HEADERS DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT mavtrack-${lib}-targets NAMESPACE mavtrack:: DESTINATION ${mavtrack_cmake_dir})
endforeach()
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/mavtrackConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/mavtrackConfig.cmake INSTALL_DESTINATION ${mavtrack_cmake_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/mavtrackConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/mavtrackConfig.cmake ${PROJECT_BINARY_DIR}/mavtrackConfigVersion.cmake
        DESTINATION ${mavtrack_cmake_dir})
