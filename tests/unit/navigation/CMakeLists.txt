trident_add_test(navigation_test LABEL unit
    SOURCES guidance_test.cpp navigator_test.cpp frames_chain_test.cpp session_log_test.cpp workflow_test.cpp
    LIBS trident_navigation trident_kernel)
