latticeskin_program(latticeskin-turntable INSTALL SOURCES main.cpp inputs.cpp render.cpp
    LIBS latticeskin_offscreen latticeskin_demo latticeskin_cli latticeskin_reference
        nlohmann_json::nlohmann_json)
