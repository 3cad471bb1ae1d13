latticeskin_test(anim
    SOURCES
        test_transform.cpp
        test_sampling.cpp
        test_blending.cpp
        test_playback.cpp
        test_events.cpp
        test_root_motion.cpp
        test_ik.cpp
        test_job_validity.cpp
        test_skinning.cpp
        test_instance.cpp
    LIBS latticeskin::anim latticeskin_allocation_counter)
