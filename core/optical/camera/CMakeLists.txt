# Camera model (pinhole + Brown-Conrady), rig, epipolar geometry, calibration files, simulated rig.
add_library(trident_camera SHARED
    src/intrinsics.cpp src/camera_model.cpp src/rig.cpp src/epipolar.cpp
    src/calibration_file.cpp src/simulated_rig.cpp)
add_library(Trident::camera ALIAS trident_camera)
target_include_directories(trident_camera PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trident_camera PUBLIC trident_sdk trident_config)
trident_own_target(trident_camera)
