# Calibration: the cameras (Zhang, unified to the middle camera; the LED wand) and the instruments (pivot, axis, drill).
# One folder and library each.
trident_add_component_dirs()
