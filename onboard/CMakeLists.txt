add_subdirectory(common)
add_subdirectory(hal)
add_subdirectory(drivers)
