trident_add_test(registration_test LABEL unit
    SOURCES paired_test.cpp safety_test.cpp tre_simulation_test.cpp correspondence_test.cpp beads_test.cpp layout_test.cpp point_io_test.cpp
    LIBS trident_registration)
