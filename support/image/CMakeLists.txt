# PNG writing and reading (stb_image_write and stb_image, whose implementations src/image.cpp
# holds, so libstb is not linked), contact sheets, a 5x7 bitmap font for captions, animated WebP
# (libwebpmux's WebPAnimEncoder).
add_library(latticeskin_image STATIC src/image.cpp src/font.cpp)
target_include_directories(latticeskin_image PUBLIC include)
target_include_directories(latticeskin_image SYSTEM PRIVATE ${STB_INCLUDE_DIRS})
target_link_libraries(latticeskin_image PUBLIC latticeskin::common latticeskin::gl
    PRIVATE PkgConfig::WEBPMUX)
latticeskin_compile_defaults(latticeskin_image)
