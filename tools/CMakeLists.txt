add_subdirectory(sim)
add_subdirectory(avsctl)
add_subdirectory(bench)
add_subdirectory(sim/engine)  # after sim/ and the onboard libraries it drives
