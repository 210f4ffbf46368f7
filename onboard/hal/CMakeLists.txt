# onboard/hal: hardware abstraction, one folder per device class (DESIGN.md §5).
add_subdirectory(can)
