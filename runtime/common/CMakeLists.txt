# Status/Result, logging, the version and the CPU query of the dispatched kernels: what every
# layer shares.
configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/latticeskin/common/version.h)

latticeskin_library(common GL_FREE
    SOURCES src/status.cpp src/binary_file.cpp src/cpu.cpp src/memory.cpp src/version.cpp
    PUBLIC_DEPS glm::glm)
target_include_directories(latticeskin_common PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/latticeskin/common/version.h
    DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/latticeskin/common)
