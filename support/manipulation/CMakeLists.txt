# Direct manipulation of a character's surface (§6.3): picking along a ray on the CPU
# deformation, and a DMFFD drag controller on top of each skeleton lattice's stack. GL-free: the
# viewer and the tests share it.
add_library(latticeskin_manipulation STATIC src/surface_drag.cpp)
target_include_directories(latticeskin_manipulation PUBLIC include)
target_link_libraries(latticeskin_manipulation
    PUBLIC latticeskin::character latticeskin::control latticeskin::lattice latticeskin::offline)
latticeskin_compile_defaults(latticeskin_manipulation)
