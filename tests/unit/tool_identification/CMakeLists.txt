trident_add_test(tool_identification_test LABEL unit
    SOURCES rigid_fit_test.cpp validation_test.cpp identification_test.cpp
    LIBS trident_tool_identification)
