# What the samples, the tools and the tests share, and nothing of the installed library: it
# depends on runtime/ and importers/ only, and samples/, tools/ and tests/ depend on it (never on
# one another).
#   cli        exit statuses, usage errors and progress output of the command-line programs
#   scenarios  procedural meshes, a procedural bend of control points, the Table 1 experiment
#   reference  the reader of the independent reference results in ../shared
#   image      PNG writing and reading, contact sheets (labelled ones), a 5x7 bitmap font
#   offscreen  GL 3.3 core contexts through OSMesa or EGL, without a display
#   scenes     what the turntable and the viewer draw (and the benchmark times): a character on
#              the GPU path, the RBF bend of Table 1, the stage, the bending cylinder
#   manipulation  direct manipulation of a character's surface (picking, DMFFD drag), GL-free
add_subdirectory(cli)
add_subdirectory(scenarios)
add_subdirectory(manipulation)
if(LATTICESKIN_BUILD_GLTF)
    add_subdirectory(reference)
endif()
if(LATTICESKIN_BUILD_GL)
    add_subdirectory(image)
    add_subdirectory(offscreen)
    add_subdirectory(scenes)
endif()
