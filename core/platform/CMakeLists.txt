# Platform and I/O: the kernel (plugins, sites, roles), configuration, frame folders, GenICam, OpenIGTLink and PLUS, report rendering.
# One folder and library each.
trident_add_component_dirs()
