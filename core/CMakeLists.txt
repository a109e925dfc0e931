# The kernel and the algorithm libraries shared by plugins and apps; each its own library.
add_subdirectory(config)
add_subdirectory(kernel)
add_subdirectory(simulation)
