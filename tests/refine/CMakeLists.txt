latticeskin_test(refine
    SOURCES
        refine_checks.cpp
        test_cell_bounds.cpp
        test_deform_vertices.cpp
        test_refine_mesh.cpp
        test_refine_update.cpp
        test_table1.cpp
        test_watertight.cpp
    LIBS latticeskin::offline latticeskin_scenarios)
# test_cell_bounds.cpp tests an internal header of the refinement.
target_include_directories(test-refine PRIVATE ${PROJECT_SOURCE_DIR}/runtime/refine/src)

# Its own program: it counts every allocation (tests/support/allocation_counter.cpp).
latticeskin_test(refine_allocation SOURCES test_no_allocation.cpp refine_checks.cpp
    LIBS latticeskin::offline latticeskin_scenarios latticeskin_allocation_counter)
