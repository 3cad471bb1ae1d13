# Procedural meshes, a procedural bend of control points and the Table 1 experiment (the RBF
# bend of the lattice corners): the scenarios the refine tests, the bench and latticeskin-table1
# share (not installed).
add_library(latticeskin_scenarios STATIC src/shapes.cpp src/bend.cpp src/table1.cpp)
target_include_directories(latticeskin_scenarios PUBLIC include)
target_link_libraries(latticeskin_scenarios
    PUBLIC latticeskin::refine latticeskin::lattice PRIVATE latticeskin::control)
latticeskin_compile_defaults(latticeskin_scenarios)
