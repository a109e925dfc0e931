trident_add_test(camera_test LABEL unit
    SOURCES camera_model_test.cpp epipolar_test.cpp calibration_file_test.cpp
    LIBS trident_camera)
trident_add_test(triangulation_test LABEL unit
    SOURCES triangulation_test.cpp
    LIBS trident_triangulation)
