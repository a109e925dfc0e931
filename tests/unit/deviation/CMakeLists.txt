trident_add_test(deviation_test LABEL unit
    SOURCES deviation_test.cpp line_fit_test.cpp stats_test.cpp report_test.cpp input_test.cpp
    LIBS trident_deviation)
