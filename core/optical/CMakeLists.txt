# Optical tracking: cameras, LED detection, trinocular matching, triangulation, tool identification, the tracking pipeline.
# One folder and library each.
trident_add_component_dirs()
