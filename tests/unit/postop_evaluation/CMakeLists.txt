trident_add_test(postop_phantom_test LABEL unit SOURCES postop_phantom_test.cpp implant_test.cpp
    LIBS trident_postop_evaluation trident_phantom)
