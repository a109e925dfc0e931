# One folder per plugin; each is a thin adapter of a core library to an SDK interface.
add_subdirectory(simulated_tracker)
