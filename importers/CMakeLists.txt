# Where assets come from: glTF files (the only user of tinygltf) and models built in code.
if(LATTICESKIN_BUILD_GLTF)
    add_subdirectory(gltf)
endif()
add_subdirectory(procedural)
