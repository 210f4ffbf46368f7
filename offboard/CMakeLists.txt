add_subdirectory(knowledge)
add_subdirectory(semantics)
add_subdirectory(service)
add_subdirectory(app)
