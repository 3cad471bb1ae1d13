# Exit statuses, usage errors and progress output of the tools and samples.
add_library(latticeskin_cli STATIC src/cli.cpp)
target_include_directories(latticeskin_cli PUBLIC include)
latticeskin_compile_defaults(latticeskin_cli)
