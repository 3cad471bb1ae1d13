# Surface deformation (paper §4): the EFFD lattice, Eq. 1, the LTT, embedding, lattice files.
latticeskin_library(lattice GL_FREE
    SOURCES
        src/deform.cpp
        src/embed.cpp
        src/evaluate.cpp
        src/lattice.cpp
        src/lattice_file.cpp
        src/ltt_candidates.cpp
    PUBLIC_DEPS latticeskin::common glm::glm)
