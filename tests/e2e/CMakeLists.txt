add_test(NAME e2e.sdk_out_of_tree
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sdk_out_of_tree.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(e2e.sdk_out_of_tree PROPERTIES LABELS e2e TIMEOUT 300)

# The README's main job until the phantom experiment exists: the simulator site in the headless shell.
add_test(NAME e2e.simulator_site_headless
    COMMAND $<TARGET_FILE:trident> run ${PROJECT_SOURCE_DIR}/resources/sites/simulator.json --headless --duration 2.5)
set_tests_properties(e2e.simulator_site_headless PROPERTIES LABELS e2e TIMEOUT 60
    PASS_REGULAR_EXPRESSION "t=2\\.0s.*handpiece OK .*reference OK"
    ENVIRONMENT "XDG_STATE_HOME=${CMAKE_BINARY_DIR}/tests/state")

# Rendered NIR frames through the trinocular tracker plugin, from a site.
add_test(NAME e2e.simulated_images_site_headless
    COMMAND $<TARGET_FILE:trident> run ${PROJECT_SOURCE_DIR}/resources/sites/simulator_images.json --headless --duration 2.5)
set_tests_properties(e2e.simulated_images_site_headless PROPERTIES LABELS e2e TIMEOUT 60
    # Both tools tracked in the last second (a non-zero rate); under the sanitizers rendering is slower
    # than 10 Hz, so the pose on display may already be STALE, as it should be.
    PASS_REGULAR_EXPRESSION "cameras: left=OK middle=OK right=OK  \\| handpiece (OK|STALE) [1-9][0-9.]* Hz.*\\| reference (OK|STALE) [1-9]"
    ENVIRONMENT "XDG_STATE_HOME=${CMAKE_BINARY_DIR}/tests/state")

# The simulated phantom experiment, through the CLI and the library.
trident_add_test(experiment_e2e_test LABEL e2e SOURCES experiment/experiment_e2e_test.cpp LIBS trident_experiment)
add_dependencies(experiment_e2e_test trident)
