trident_add_test(image_simulation_test LABEL unit SOURCES image_simulation_test.cpp
    LIBS trident_image_simulation trident_frame_io trident_detection)
