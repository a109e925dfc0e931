trident_add_test(sdk_test LABEL unit SOURCES frames_test.cpp status_test.cpp LIBS trident_sdk)
trident_add_test(config_test LABEL unit SOURCES json_reader_test.cpp site_config_test.cpp
    LIBS trident_config trident_kernel)
trident_add_test(kernel_test LABEL unit SOURCES sha256_test.cpp monitor_test.cpp LIBS trident_kernel)
trident_add_test(simulation_test LABEL unit SOURCES motion_test.cpp pose_simulator_test.cpp remote_motion_test.cpp
    LIBS trident_simulation)
# One folder per component.
trident_add_component_dirs()
