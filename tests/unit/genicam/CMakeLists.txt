if(NOT TARGET trident_genicam)
    return()
endif()
trident_add_test(genicam_test LABEL unit SOURCES assembler_test.cpp LIBS trident_genicam trident_config)
