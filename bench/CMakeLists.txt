find_package(benchmark REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)

# Google Benchmark micro benchmarks.
add_executable(mavtrack_bench simulator_bench.cpp tracker_bench.cpp)
target_link_libraries(mavtrack_bench PRIVATE mavtrack::tracker mavtrack::sim benchmark::benchmark)

# mavtrack-bench: the standard workloads, with the original implementation's PCL pipeline as the
# baseline when PCL is installed (a benchmark-only dependency: scripts/install-deps.sh bench).
option(MAVTRACK_PCL_BASELINE "Build the PCL baseline of mavtrack-bench when PCL is found" ON)
add_executable(mavtrack-bench mavtrack_bench_main.cpp workloads.cpp baseline.cpp)
target_link_libraries(mavtrack-bench PRIVATE mavtrack::io mavtrack::eval mavtrack::sim mavtrack::tracker CLI11::CLI11 fmt::fmt)
if(MAVTRACK_PCL_BASELINE)
  find_package(PCL 1.10 QUIET COMPONENTS common kdtree filters)
endif()
if(MAVTRACK_PCL_BASELINE AND PCL_FOUND)
  message(STATUS "mavtrack-bench: PCL ${PCL_VERSION} baseline")
  target_sources(mavtrack-bench PRIVATE pcl_baseline.cpp)
  target_include_directories(mavtrack-bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_link_libraries(mavtrack-bench PRIVATE ${PCL_LIBRARIES})
else()
  message(STATUS "mavtrack-bench: no PCL baseline (PCL not found or MAVTRACK_PCL_BASELINE=OFF)")
  target_sources(mavtrack-bench PRIVATE no_pcl_baseline.cpp)
endif()
