# Robustness (issue 9): the bad-input catalogue, mutated files, numerical edge cases. The
# threading test has its own program with the label threading, which scripts/test --tsan runs
# under ThreadSanitizer.
latticeskin_test(robustness
    SOURCES
        catalogue.cpp
        peak_memory.cpp
        test_catalogue.cpp
        test_mutations.cpp
        test_numerical.cpp
    LIBS latticeskin_test_gltf latticeskin::offline)

latticeskin_test(threading
    SOURCES test_threading.cpp
    LIBS latticeskin_test_gltf latticeskin::offline latticeskin::procedural Threads::Threads)
