# The package test: installs the build tree into a temporary prefix, configures and builds the
# consumer project (this directory) against it with find_package(mavtrack COMPONENTS tracker),
# runs it and checks what it prints.
#   cmake -DBUILD_DIR=... -DWORK_DIR=... -DGENERATOR=... -DCXX_COMPILER=... -DBUILD_TYPE=...
#         [-DLINK_FLAGS=...] -P run_consumer_test.cmake
foreach(var BUILD_DIR WORK_DIR GENERATOR CXX_COMPILER BUILD_TYPE)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "run_consumer_test.cmake: ${var} not set")
  endif()
endforeach()

function(run step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT code EQUAL 0)
    message(FATAL_ERROR "${step} failed (${code}):\n${out}")
  endif()
  set(output "${out}" PARENT_SCOPE)
endfunction()

set(prefix ${WORK_DIR}/prefix)
set(build ${WORK_DIR}/build)
file(REMOVE_RECURSE ${WORK_DIR})

run("cmake --install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
run("configuring the consumer" ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_LIST_DIR} -B ${build} -G ${GENERATOR}
    -DCMAKE_BUILD_TYPE=${BUILD_TYPE} -DCMAKE_CXX_COMPILER=${CXX_COMPILER} -DCMAKE_PREFIX_PATH=${prefix}
    "-DCMAKE_EXE_LINKER_FLAGS=${LINK_FLAGS}")
string(FIND "${output}" "from ${prefix}/" at)
if(at EQUAL -1)
  message(FATAL_ERROR "the consumer did not find the installed package:\n${output}")
endif()
run("building the consumer" ${CMAKE_COMMAND} --build ${build})
run("running the consumer" ${build}/consumer)
message(STATUS "consumer: ${output}")
if(NOT output MATCHES "^[1-9][0-9]* estimates, [1-9][0-9]* with points, last at 1\\.0 s: tracked at \\(5\\.0, 0\\.0, 0\\.0\\) m\n$")
  message(FATAL_ERROR "unexpected consumer output: ${output}")
endif()
file(REMOVE_RECURSE ${WORK_DIR})
