add_subdirectory(service)
add_subdirectory(app)
