# ctest driver: install the build tree into a fresh prefix; make the bake the consumer plays
# (consumer-strip writes a glTF, latticeskin-bake bakes it); configure and build the consumer
# project against the prefix; check that its link line and its symbols hold no glTF, JSON or
# Eigen code; run it on the bake. Arguments: BUILD_DIR SOURCE_DIR WORK_DIR GENERATOR
# CXX_COMPILER STRIP_WRITER BAKE_TOOL and optionally SANITIZE.
file(REMOVE_RECURSE ${WORK_DIR})

function(run_step what)
    execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
    if(NOT rc EQUAL 0)
        message(FATAL_ERROR "consumer: ${what} failed (${rc})\n${out}\n${err}")
    endif()
    message(STATUS "consumer: ${what}: ok")
    set(step_output "${out}" PARENT_SCOPE)
endfunction()

# What must not reach a runtime-only program: the importer and its parsers, the offline
# builders and their solver.
set(offline_only "tinygltf|nlohmann|Eigen|eigen|latticeskin_gltf|latticeskin_offline|libstb")

run_step("install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR}/prefix)
run_step("write the strip model" ${STRIP_WRITER} ${WORK_DIR}/strip.gltf)
run_step("bake it" ${BAKE_TOOL} ${WORK_DIR}/strip.gltf -o ${WORK_DIR}/strip.bake)
set(flags "")
if(SANITIZE)
    set(flags "-fsanitize=${SANITIZE}")
endif()
run_step("configure" ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/build -G ${GENERATOR}
    -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
    "-DCMAKE_CXX_FLAGS=${flags}" -DCMAKE_BUILD_TYPE=Release)
run_step("build" ${CMAKE_COMMAND} --build ${WORK_DIR}/build)

if(GENERATOR STREQUAL "Ninja")
    run_step("link line" ${CMAKE_COMMAND} --build ${WORK_DIR}/build -- -t commands consumer)
    string(REGEX MATCH "[^\n]*-o consumer[^\n]*" link_line "${step_output}")
    if(NOT link_line)
        message(FATAL_ERROR "consumer: no link command for consumer in\n${step_output}")
    endif()
    if(link_line MATCHES "(${offline_only})")
        message(FATAL_ERROR "consumer: the link line holds ${CMAKE_MATCH_1}:\n${link_line}")
    endif()
    message(STATUS "consumer: link line: ${link_line}")
endif()
run_step("symbols" nm -C ${WORK_DIR}/build/consumer)
string(REGEX MATCH "[^\n]*(tinygltf|nlohmann|Eigen::|latticeskin::offline|latticeskin::gltf)[^\n]*"
    symbol "${step_output}")
if(symbol)
    message(FATAL_ERROR "consumer: the program holds offline code: ${symbol}")
endif()

run_step("run" ${WORK_DIR}/build/consumer ${WORK_DIR}/strip.bake)
message(STATUS "${step_output}")
