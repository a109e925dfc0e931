trident_add_test(igt_streaming_test LABEL integration SOURCES streaming_test.cpp LIBS trident_igt)
trident_add_test(igt_plugins_test LABEL integration SOURCES plugins_test.cpp LIBS trident_kernel trident_igt)
add_dependencies(igt_plugins_test openigtlink_server plus_recorder sequence_replay)
# The sinks through `trident run`, and the recordings as input of `trident calibrate pivot` and `trident register`.
trident_add_test(igt_cli_test LABEL integration SOURCES cli_test.cpp LIBS trident_igt)
add_dependencies(igt_cli_test trident simulated_tracker openigtlink_server plus_recorder sequence_replay)
# Touch detection on a real pointer recording (PLUS Toolkit's test data, tests/data/plus-landmarks).
trident_add_test(igt_plus_landmarks_test LABEL integration SOURCES plus_landmarks_test.cpp
    LIBS trident_igt trident_registration)
add_dependencies(igt_plus_landmarks_test trident)
