latticeskin_test(refine
    SOURCES
        refine_checks.cpp
        test_cell_bounds.cpp
        test_deform_vertices.cpp
        test_periodic.cpp
        test_refine_mesh.cpp
        test_refine_update.cpp
        test_table1.cpp
        test_watertight.cpp test_budget.cpp
    LIBS latticeskin::offline latticeskin_scenarios)
# test_cell_bounds.cpp tests an internal header of the refinement.
target_include_directories(test-refine PRIVATE ${PROJECT_SOURCE_DIR}/runtime/refine/src)
# The cell bounds are a dispatched kernel: their tests also run with the portable variant.
latticeskin_portable_tests(refine "cell bounds*")

# Its own program: it counts every allocation (tests/support/allocation_counter.cpp).
latticeskin_test(refine_allocation SOURCES test_no_allocation.cpp refine_checks.cpp
    LIBS latticeskin::offline latticeskin_scenarios latticeskin_allocation_counter)

# latticeskin-table1 end to end, on a mesh the test writes with the glTF writer (so not in
# core-only builds).
if(LATTICESKIN_BUILD_GLTF)
    latticeskin_test(table1_tool SOURCES test_table1_tool.cpp
        LIBS latticeskin::gltf latticeskin_scenarios latticeskin_test_gltf
            nlohmann_json::nlohmann_json)
    target_compile_definitions(test-table1_tool PRIVATE
        LATTICESKIN_TABLE1="$<TARGET_FILE:latticeskin-table1>"
        $<$<BOOL:${LATTICESKIN_BUILD_GL}>:LATTICESKIN_TABLE1_IMAGES>)
    add_dependencies(test-table1_tool latticeskin-table1)
endif()
