add_subdirectory(sim)
add_subdirectory(avsctl)
add_subdirectory(bench)
