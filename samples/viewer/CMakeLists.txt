# The windowed viewer: GLFW and the system's libGL (never OSMesa in the same program).
latticeskin_program(latticeskin-viewer INSTALL SOURCES main.cpp
    LIBS latticeskin_demo latticeskin_cli glfw OpenGL::GL)
