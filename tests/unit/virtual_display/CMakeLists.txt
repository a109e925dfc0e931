if(NOT TARGET trident_virtual_display)
    return()
endif()
trident_add_test(virtual_display_test LABEL unit SOURCES virtual_display_test.cpp LIBS trident_virtual_display)
