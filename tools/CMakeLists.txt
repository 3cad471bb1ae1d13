# Offline and measuring tools: bench, inspect, bake, table1.
add_subdirectory(bench)
add_subdirectory(inspect)
add_subdirectory(bake)
add_subdirectory(table1)
