# ctest driver: install the build tree into a fresh prefix; make the bake the consumer plays
# (consumer-strip builds and bakes it with latticeskin::offline); configure, build and run the
# consumer project against the prefix, once with the core component alone (whose link line and
# symbols must hold no glTF, JSON or Eigen code) and once with every component the package has
# (COMPONENTS, comma-separated); check that asking for a component the package lacks fails.
# Arguments: BUILD_DIR SOURCE_DIR WORK_DIR GENERATOR CXX_COMPILER COMPONENTS SHARED SOVERSION
# STRIP_BAKER and optionally SANITIZE.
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
if(SHARED)
    # The loader finds liblatticeskin_common.so.<SOVERSION>, a link to the versioned file.
    file(GLOB libdirs LIST_DIRECTORIES true ${WORK_DIR}/prefix/lib*)
    find_file(soname_link liblatticeskin_common.so.${SOVERSION} PATHS ${libdirs}
        PATH_SUFFIXES ${CMAKE_LIBRARY_ARCHITECTURE} NO_DEFAULT_PATH NO_CACHE)
    if(NOT soname_link OR NOT IS_SYMLINK ${soname_link})
        message(FATAL_ERROR "consumer: no liblatticeskin_common.so.${SOVERSION} link installed")
    endif()
    message(STATUS "consumer: ${soname_link}: ok")
endif()

run_step("bake the strip model" ${STRIP_BAKER} ${WORK_DIR}/strip.bake)

set(flags "")
if(SANITIZE)
    set(flags "-fsanitize=${SANITIZE}")
endif()
function(configure_consumer name components)
    run_step("configure (${components})" ${CMAKE_COMMAND} -S ${SOURCE_DIR}
        -B ${WORK_DIR}/build-${name} -G ${GENERATOR} -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix
        -DCMAKE_CXX_COMPILER=${CXX_COMPILER} "-DCMAKE_CXX_FLAGS=${flags}"
        -DCMAKE_BUILD_TYPE=Release -DCONSUMER_COMPONENTS=${components}
        -DCONSUMER_SHARED=${SHARED})
endfunction()

set(configurations core)
if(NOT COMPONENTS STREQUAL "core")
    list(APPEND configurations ${COMPONENTS})
endif()
foreach(components IN LISTS configurations)
    string(MAKE_C_IDENTIFIER "${components}" name)
    configure_consumer(${name} ${components})
    run_step("build (${components})" ${CMAKE_COMMAND} --build ${WORK_DIR}/build-${name})
    run_step("run (${components})" ${WORK_DIR}/build-${name}/consumer ${WORK_DIR}/strip.bake)
    message(STATUS "${step_output}")
endforeach()

# The runtime alone holds nothing of the offline side (a static build: shared libraries keep
# their dependencies to themselves).
if(GENERATOR STREQUAL "Ninja" AND NOT SHARED)
    run_step("link line" ${CMAKE_COMMAND} --build ${WORK_DIR}/build-core -- -t commands consumer)
    string(REGEX MATCH "[^\n]*-o consumer[^\n]*" link_line "${step_output}")
    if(NOT link_line)
        message(FATAL_ERROR "consumer: no link command for consumer in\n${step_output}")
    endif()
    if(link_line MATCHES "(${offline_only})")
        message(FATAL_ERROR "consumer: the link line holds ${CMAKE_MATCH_1}:\n${link_line}")
    endif()
    message(STATUS "consumer: link line: ${link_line}")
endif()
run_step("symbols" nm -C ${WORK_DIR}/build-core/consumer)
string(REGEX MATCH "[^\n]*(tinygltf|nlohmann|Eigen::|latticeskin::offline|latticeskin::gltf)[^\n]*"
    symbol "${step_output}")
if(symbol)
    message(FATAL_ERROR "consumer: the program holds offline code: ${symbol}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/build-missing
        -G ${GENERATOR} -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
        -DCONSUMER_COMPONENTS=core,no_such_component
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "no_such_component")
    message(FATAL_ERROR "consumer: a missing component did not fail find_package (${rc})\n${err}")
endif()
message(STATUS "consumer: a missing component fails find_package: ok")
