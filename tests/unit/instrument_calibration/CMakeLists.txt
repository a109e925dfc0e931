trident_add_test(instrument_calibration_test LABEL unit
    SOURCES pose_io_test.cpp pivot_test.cpp pivot_ndi_test.cpp axis_drill_test.cpp instrument_file_test.cpp
    LIBS trident_instrument_calibration)
