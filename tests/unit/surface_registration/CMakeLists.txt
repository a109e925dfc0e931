trident_add_test(surface_registration_test LABEL unit
    SOURCES enamel_surface_test.cpp trace_simulation_test.cpp trace_registration_test.cpp
    LIBS trident_surface_registration trident_phantom)
