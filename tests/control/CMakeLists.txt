latticeskin_test(control
    SOURCES
        control_fixtures.cpp
        test_dmffd.cpp
        test_fem.cpp
        test_mass_spring.cpp
        test_rbf.cpp
        test_skeletal.cpp
        test_stack.cpp
    LIBS latticeskin::offline latticeskin_scenarios Eigen3::Eigen)

# Its own program: it counts every allocation (tests/support/allocation_counter.cpp).
latticeskin_test(control_allocation
    SOURCES
        control_fixtures.cpp
        test_no_allocation.cpp
    LIBS latticeskin::offline latticeskin_allocation_counter)
