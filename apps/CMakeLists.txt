# The command-line shell and headless harness (trident), and the clinical GUI (trident-gui).
trident_add_component_dirs()
