# Trinocular camera calibration (paper section 2.1.1, eqs. 1-6): chessboard / ChArUco detection
# (OpenCV, aruco), Zhang's method per camera, extrinsics relative to the middle camera, a joint
# bundle adjustment (Ceres, Huber loss), the report, OpenCV YAML export; the LED-wand calibration
# (essential matrix, wand-length-constrained bundle adjustment).
find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d aruco)
find_package(Ceres REQUIRED)
add_library(trident_camera_calibration SHARED
    src/board.cpp src/calibrate.cpp src/bundle_adjustment.cpp src/opencv_yaml.cpp src/board_target.cpp
    src/views.cpp src/wand.cpp)
add_library(Trident::camera_calibration ALIAS trident_camera_calibration)
target_include_directories(trident_camera_calibration PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(trident_camera_calibration SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(trident_camera_calibration
    PUBLIC trident_sdk trident_config trident_camera trident_image_simulation trident_detection opencv_core
    PRIVATE trident_frame_io trident_triangulation opencv_imgproc opencv_calib3d opencv_aruco Ceres::ceres)
trident_own_target(trident_camera_calibration)
