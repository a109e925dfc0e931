# The patient side: CBCT/DICOM, registration (fiducial, trace), implant planning, deviation, post-operative evaluation.
# One folder and library each.
trident_add_component_dirs()
