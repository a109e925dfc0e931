if(NOT TARGET trident_virtual_display)
    return()
endif()
trident_add_test(virtual_display_xvfb_test LABEL integration SOURCES virtual_display_xvfb_test.cpp
    LIBS trident_virtual_display)
