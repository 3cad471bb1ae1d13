# The windowed viewer: GLFW and the system's libGL (never OSMesa in the same program).
latticeskin_program(latticeskin-viewer INSTALL
    SOURCES main.cpp direct_manipulation.cpp animation_controls.cpp overlay.cpp
    LIBS latticeskin_demo latticeskin_manipulation latticeskin_cli glfw OpenGL::GL)
