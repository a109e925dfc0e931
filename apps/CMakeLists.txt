add_subdirectory(trident)
