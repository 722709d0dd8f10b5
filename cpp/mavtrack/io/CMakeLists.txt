# mavtrack_io: file formats (recordings, trajectories, scan tables, track outputs) and the YAML
# configuration files, on top of the tracker, the simulator's types and the evaluation's results.
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)

add_library(mavtrack_io
  kitti_bin.cpp
  lvx.cpp
  pcd.cpp
  ply_recording.cpp
  recording.cpp
  scan_table.cpp
  scenario_yaml.cpp
  svg_plot.cpp
  track_output.cpp
  tracker_config_yaml.cpp
  trajectory_csv.cpp
  tum.cpp
  yaml_reader.cpp
  printable.hpp
  yaml_reader.hpp)  # internal: not installed
target_sources(mavtrack_io PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR}/cpp FILES
  kitti_bin.hpp
  lvx.hpp
  pcd.hpp
  ply_recording.hpp
  point_batcher.hpp
  recording.hpp
  scan_table.hpp
  scenario_yaml.hpp
  svg_plot.hpp
  track_output.hpp
  tracker_config_yaml.hpp
  trajectory_csv.hpp
  tum.hpp)
# The headers use the tracker's and the simulator's types and return nlohmann::json; the
# evaluation's results (metrics_json), yaml-cpp and fmt stay inside the library.
target_link_libraries(mavtrack_io
  PUBLIC mavtrack_tracker mavtrack_sim nlohmann_json::nlohmann_json
  PRIVATE mavtrack_eval yaml-cpp fmt::fmt)
target_compile_features(mavtrack_io PUBLIC cxx_std_20)
set_target_properties(mavtrack_io PROPERTIES EXPORT_NAME io)
add_library(mavtrack::io ALIAS mavtrack_io)
