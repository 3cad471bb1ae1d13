# Offscreen GL 3.3 core contexts through OSMesa or EGL without a display.
add_library(latticeskin_offscreen STATIC src/context.cpp)
target_include_directories(latticeskin_offscreen PUBLIC include)
target_link_libraries(latticeskin_offscreen
    PUBLIC latticeskin_image latticeskin::gl
    PRIVATE PkgConfig::OSMESA PkgConfig::EGL)
latticeskin_compile_defaults(latticeskin_offscreen)
