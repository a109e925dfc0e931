trident_add_test(case_cli_test LABEL integration SOURCES case_cli_test.cpp
    LIBS Eigen3::Eigen nlohmann_json::nlohmann_json trident_igt)
add_dependencies(case_cli_test trident simulated_tracker plus_recorder instrument_file)
