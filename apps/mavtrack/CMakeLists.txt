add_executable(mavtrack main.cpp)
target_link_libraries(mavtrack PRIVATE mavtrack_io CLI11::CLI11 TBB::tbb)
