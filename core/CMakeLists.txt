# The kernel and the algorithm libraries shared by plugins and apps, grouped by subsystem; one folder
# and library each inside a group.
trident_add_component_dirs()
