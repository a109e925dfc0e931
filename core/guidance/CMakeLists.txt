# Navigation: the navigator and its guidance, the navigation engine of the kernel's session, the virtual display.
# One folder and library each.
trident_add_component_dirs()
