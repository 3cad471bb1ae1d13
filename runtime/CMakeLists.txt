# One folder, and one target, per layer of the paper. Everything but gl/ is GL-free; each
# folder's CMakeLists.txt calls latticeskin_library().
set(core_layers common anim lattice refine control character)
foreach(layer ${core_layers})
    add_subdirectory(${layer})
endforeach()

# latticeskin::core: every GL-free layer in one target.
add_library(latticeskin_core INTERFACE)
add_library(latticeskin::core ALIAS latticeskin_core)
set_target_properties(latticeskin_core PROPERTIES EXPORT_NAME core)
list(TRANSFORM core_layers PREPEND latticeskin_)
target_link_libraries(latticeskin_core INTERFACE ${core_layers})
set_property(GLOBAL APPEND PROPERTY LATTICESKIN_COMPONENT_core_TARGETS latticeskin_core)

# The runtime types' private parts, for the builders of latticeskin::offline: the access structs
# (e.g. CharacterAssetAccess) in the layers' internal headers. Build tree only, never installed.
add_library(latticeskin_builder_access INTERFACE)
target_include_directories(latticeskin_builder_access INTERFACE
    ${CMAKE_CURRENT_SOURCE_DIR}/lattice/src ${CMAKE_CURRENT_SOURCE_DIR}/refine/src
    ${CMAKE_CURRENT_SOURCE_DIR}/character/src)

if(LATTICESKIN_BUILD_GL)
    add_subdirectory(gl)
endif()
