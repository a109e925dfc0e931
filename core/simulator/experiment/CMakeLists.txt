# The simulated phantom experiment (paper section 3): every step through the real pipeline, with the
# truth kept apart for scoring only.
add_library(trident_experiment SHARED src/config.cpp src/experiment.cpp src/report.cpp)
add_library(Trident::experiment ALIAS trident_experiment)
target_include_directories(trident_experiment PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The kernel is public: runExperiment takes the site's roles (kernel::PatientRoles) from a kernel::Session.
target_link_libraries(trident_experiment PUBLIC trident_sdk trident_config trident_camera trident_deviation trident_kernel
    PRIVATE trident_image_simulation trident_tracking trident_camera_calibration
    trident_instrument_calibration trident_navigation trident_phantom trident_planning trident_registration)
trident_own_target(trident_experiment)
