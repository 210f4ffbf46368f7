# tools/sim: see the module README or header comments.
add_subdirectory(world)
add_subdirectory(drives)
add_subdirectory(worldgen)
add_subdirectory(render)
