# A project outside latticeskin's build, as an engine would write it: it finds the installed
# package and links the runtime (latticeskin::core) alone, to play a bake. Built with
# -fno-exceptions, as many engines are.
cmake_minimum_required(VERSION 3.25)
project(latticeskin_consumer LANGUAGES CXX)

find_package(latticeskin 0.1 REQUIRED)

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE latticeskin::core)
target_compile_options(consumer PRIVATE -fno-exceptions -Wall -Wextra -Werror)
