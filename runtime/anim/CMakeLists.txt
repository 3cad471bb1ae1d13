# Skeletal animation: the runtime's asset types (skeleton, clips, meshes, skins), playback,
# sampling, blending (additive, masked), local-to-model, inverse kinematics, skinning matrices and
# the reference CPU skinning path.
latticeskin_library(anim GL_FREE
    SOURCES
        src/transform.cpp
        src/skeleton.cpp
        src/model.cpp
        src/pose.cpp
        src/sampling.cpp
        src/blending.cpp
        src/animator.cpp
        src/local_to_model.cpp
        src/ik.cpp
        src/skinning.cpp
        src/instance.cpp
    PUBLIC_DEPS latticeskin::common glm::glm)
