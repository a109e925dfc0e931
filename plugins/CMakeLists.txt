# One folder per plugin; each is a thin adapter of a core library to an SDK interface.
trident_add_component_dirs()
