trident_add_test(camera_calibration_cli_test LABEL integration SOURCES camera_calibration_cli_test.cpp
    LIBS trident_camera trident_config)
add_dependencies(camera_calibration_cli_test trident)
trident_add_test(wand_cli_test LABEL integration SOURCES wand_cli_test.cpp
    LIBS trident_camera trident_config)
add_dependencies(wand_cli_test trident)
