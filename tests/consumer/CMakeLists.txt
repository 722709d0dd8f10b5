# A project outside the mavtrack tree that uses the installed tracker library, as a user's would.
# The package test (tests/CMakeLists.txt: package.consumer) installs the build into a temporary
# prefix, builds this against it and runs it.
cmake_minimum_required(VERSION 3.25)
project(mavtrack_consumer LANGUAGES CXX)

find_package(mavtrack 0.1 REQUIRED COMPONENTS tracker)

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE mavtrack::tracker)

# What the package promises: the tracker component brings Eigen and nothing of the other
# components or their dependencies; io brings the components it needs and its dependencies; an
# unknown component is an error.
message(STATUS "mavtrack ${mavtrack_VERSION} from ${mavtrack_DIR}")
foreach(target mavtrack::sim mavtrack::eval mavtrack::io yaml-cpp fmt::fmt nlohmann_json::nlohmann_json)
  if(TARGET ${target})
    message(FATAL_ERROR "find_package(mavtrack COMPONENTS tracker) defined ${target}")
  endif()
endforeach()
if(NOT TARGET Eigen3::Eigen)
  message(FATAL_ERROR "find_package(mavtrack COMPONENTS tracker) did not find Eigen")
endif()
find_package(mavtrack REQUIRED COMPONENTS io)
foreach(target mavtrack::tracker mavtrack::sim mavtrack::eval mavtrack::io yaml-cpp fmt::fmt nlohmann_json::nlohmann_json)
  if(NOT TARGET ${target})
    message(FATAL_ERROR "find_package(mavtrack COMPONENTS io) did not define ${target}")
  endif()
endforeach()
find_package(mavtrack QUIET COMPONENTS tracker no_such_component)
if(mavtrack_FOUND)
  message(FATAL_ERROR "find_package(mavtrack COMPONENTS no_such_component) succeeded")
endif()
