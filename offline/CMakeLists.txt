# What is computed once, apart from the runtime (as ozz-animation keeps its offline builders):
# lattice building (LTT raster sweep, generators), the skeletal least-squares fit and the DMFFD
# and RBF factorisations (Eigen), refinement-mesh building (welding, adjacency, centroid
# embedding), the character set-up and bake writing. A game that loads bakes links the runtime
# (latticeskin::core) alone. The builders reach the runtime types' private parts through the
# access structs of runtime/*/src (latticeskin_builder_access), never installed.
latticeskin_library(offline GL_FREE COMPONENT offline
    SOURCES
        src/bake_writer.cpp
        src/character_builder.cpp
        src/dmffd_builder.cpp
        src/fem_body_builder.cpp
        src/generators.cpp
        src/lattice_builder.cpp
        src/rbf_builder.cpp
        src/refine_mesh_builder.cpp
        src/skeletal_fit.cpp
    PUBLIC_DEPS latticeskin::core
    PRIVATE_DEPS $<BUILD_INTERFACE:Eigen3::Eigen> $<BUILD_INTERFACE:latticeskin_builder_access>)
