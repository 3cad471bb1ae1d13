# Procedural meshes, a procedural bend of control points, the Table 1 experiment (the RBF
# bend of the lattice corners) and the twisted limb (a cylinder lattice against the box the
# character layer fits): the scenarios the tests, the bench and latticeskin-table1 share (not
# installed).
add_library(latticeskin_scenarios STATIC src/shapes.cpp src/bend.cpp src/table1.cpp src/twist.cpp)
target_include_directories(latticeskin_scenarios PUBLIC include)
target_link_libraries(latticeskin_scenarios
    PUBLIC latticeskin::offline PRIVATE latticeskin::control latticeskin::character)
latticeskin_compile_defaults(latticeskin_scenarios)
