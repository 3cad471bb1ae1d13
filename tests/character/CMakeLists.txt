latticeskin_test(character
    SOURCES test_character.cpp test_bake.cpp
    LIBS latticeskin::offline latticeskin::gltf latticeskin::procedural
        latticeskin_allocation_counter)

latticeskin_test(character_conformance
    SOURCES test_fidelity.cpp
    LIBS latticeskin::offline latticeskin::gltf latticeskin_reference
    LABELS conformance)
