find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
trident_add_test(camera_calibration_test LABEL unit
    SOURCES board_test.cpp calibration_test.cpp simulated_truth_test.cpp stereo_real_test.cpp wand_test.cpp
    LIBS trident_camera_calibration trident_image_simulation opencv_imgcodecs opencv_calib3d)
