# glTF 2.0 import and export. The only place that includes tiny_gltf.h; tinygltf and
# nlohmann_json may throw, so this target keeps exceptions on and catches them all inside.
# Debian's libtinygltf and libstb are built without instrumentation, so the fuzz build compiles
# both from their headers here instead (src/third_party.cpp); a program never gets both copies.
if(LATTICESKIN_FUZZ)
    set(third_party_sources src/third_party.cpp)
    set(third_party_libraries "")
else()
    set(third_party_sources "")
    set(third_party_libraries TinyGLTF::TinyGLTF PkgConfig::STB)
endif()
latticeskin_library(gltf COMPONENT gltf
    SOURCES
        src/import.cpp
        src/prepass.cpp
        src/glb.cpp
        src/accessor.cpp
        src/convert_scene.cpp
        src/convert_mesh.cpp
        src/convert_animation.cpp
        src/convert_material.cpp
        src/image_decode.cpp
        src/writer.cpp
        src/base64.cpp
        ${third_party_sources}
    PUBLIC_DEPS latticeskin::anim
    PRIVATE_DEPS ${third_party_libraries} nlohmann_json::nlohmann_json)
if(LATTICESKIN_FUZZ)
    target_include_directories(latticeskin_gltf SYSTEM PRIVATE ${STB_INCLUDE_DIRS})
endif()
