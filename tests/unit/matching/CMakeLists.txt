trident_add_test(matching_test LABEL unit SOURCES matching_test.cpp LIBS trident_matching)
