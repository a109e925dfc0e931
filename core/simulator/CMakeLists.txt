# Simulation: pose- and image-level trackers, the phantom and its scans, the phantom experiment of paper section 3.
# One folder and library each.
trident_add_component_dirs()
