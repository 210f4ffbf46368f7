# onboard/drivers: device drivers above onboard/hal (DESIGN.md §5).
add_subdirectory(canopen)
