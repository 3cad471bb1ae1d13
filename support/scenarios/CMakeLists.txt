# Procedural meshes, a procedural bend of control points and the Table 1 experiment: the
# scenarios the refine tests and the bench share (not installed).
add_library(latticeskin_scenarios STATIC src/shapes.cpp src/bend.cpp src/table1.cpp)
target_include_directories(latticeskin_scenarios PUBLIC include)
target_link_libraries(latticeskin_scenarios PUBLIC latticeskin::offline)
latticeskin_compile_defaults(latticeskin_scenarios)
