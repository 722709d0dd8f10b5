file(GLOB bench_sources CONFIGURE_DEPENDS *.cpp)
add_executable(mavtrack_bench ${bench_sources})
target_link_libraries(mavtrack_bench PRIVATE mavtrack_io benchmark::benchmark)
