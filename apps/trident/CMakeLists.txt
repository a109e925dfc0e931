add_executable(trident src/main.cpp src/plugins_command.cpp src/run_command.cpp src/track_command.cpp
    src/simulate_command.cpp src/simulate_phantom_command.cpp src/simulate_calibration_command.cpp src/simulate_experiment_command.cpp src/bench_command.cpp src/calibrate_command.cpp
    src/calibrate_cameras_command.cpp src/dicom_command.cpp src/register_command.cpp src/plan_command.cpp
    src/report_command.cpp src/replay_command.cpp src/case_command.cpp src/evaluate_command.cpp)
target_link_libraries(trident PRIVATE trident_kernel trident_config trident_tracking trident_frame_io
    trident_image_simulation trident_triangulation trident_detection_opencv trident_instrument_calibration
    trident_dicom trident_phantom trident_registration trident_planning trident_deviation trident_report_render trident_camera_calibration
    trident_navigation trident_navigation_engine trident_experiment trident_igt CLI11::CLI11 spdlog::spdlog Threads::Threads)
target_compile_definitions(trident PRIVATE TRIDENT_VERSION="${PROJECT_VERSION}")
trident_own_target(trident)
install(TARGETS trident RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
