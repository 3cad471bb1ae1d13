# PNG writing (stb_image_write, whose implementation src/image.cpp holds, so libstb is not
# linked) and contact sheets.
add_library(latticeskin_image STATIC src/image.cpp)
target_include_directories(latticeskin_image PUBLIC include)
target_include_directories(latticeskin_image SYSTEM PRIVATE ${STB_INCLUDE_DIRS})
target_link_libraries(latticeskin_image PUBLIC latticeskin::common latticeskin::gl)
latticeskin_compile_defaults(latticeskin_image)
