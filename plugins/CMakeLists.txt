# One folder per plugin; each is a thin adapter of a core library to an SDK interface.
add_subdirectory(simulated_tracker)
add_subdirectory(trinocular_nir_tracker)
add_subdirectory(frame_folder)
