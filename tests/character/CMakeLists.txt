latticeskin_test(character
    SOURCES test_character.cpp test_character_animation.cpp test_bake.cpp test_fem_body.cpp
        test_implicit_body.cpp test_skeleton_lattice.cpp
        test_bounds.cpp test_refinement.cpp ../refine/refine_checks.cpp
    LIBS latticeskin::offline latticeskin::gltf latticeskin::procedural latticeskin_scenarios
        latticeskin_allocation_counter)
target_include_directories(test-character PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../refine)

latticeskin_test(character_conformance
    SOURCES test_fidelity.cpp
    LIBS latticeskin::offline latticeskin::gltf latticeskin_reference
    LABELS conformance)

# Direct manipulation through the viewer's code (support/manipulation): it counts allocations.
latticeskin_test(surface_drag SOURCES test_surface_drag.cpp
    LIBS latticeskin_manipulation latticeskin::procedural latticeskin_allocation_counter)

# Replaces latticeskin_allocate / latticeskin_deallocate, for the whole program: its own.
latticeskin_test(allocator SOURCES test_allocator.cpp
    LIBS latticeskin::offline latticeskin::procedural latticeskin_allocation_counter)
