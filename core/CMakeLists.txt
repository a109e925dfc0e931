# The kernel and the algorithm libraries shared by plugins and apps; one folder and library each.
trident_add_component_dirs()
