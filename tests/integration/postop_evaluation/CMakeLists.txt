trident_add_test(postop_evaluation_test LABEL integration SOURCES evaluate_test.cpp
    LIBS trident_postop_evaluation trident_phantom)
