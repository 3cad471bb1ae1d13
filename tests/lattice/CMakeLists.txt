latticeskin_test(lattice
    SOURCES
        test_deform.cpp
        test_embed.cpp
        test_evaluate.cpp
        test_lattice.cpp
        test_lattice_file.cpp
        test_twist.cpp
        test_wrapping.cpp
        lattice_fixtures.cpp
    LIBS latticeskin::offline latticeskin_scenarios)
