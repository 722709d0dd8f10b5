add_executable(mavtrack main.cpp simulate.cpp track.cpp eval.cpp demo.cpp experiment.cpp options.cpp report.cpp)
target_link_libraries(mavtrack PRIVATE mavtrack_io CLI11::CLI11 TBB::tbb)
target_compile_definitions(mavtrack PRIVATE MAVTRACK_VERSION="${PROJECT_VERSION}")
