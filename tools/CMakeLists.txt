# Offline and measuring tools: bench, inspect, bake.
add_subdirectory(bench)
add_subdirectory(inspect)
add_subdirectory(bake)
