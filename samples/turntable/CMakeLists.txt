latticeskin_program(latticeskin-turntable INSTALL SOURCES main.cpp
    LIBS latticeskin_offscreen latticeskin_demo latticeskin_cli)
