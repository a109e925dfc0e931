trident_add_test(deviation_cli_test LABEL integration SOURCES deviation_cli_test.cpp LIBS trident_kernel
    nlohmann_json::nlohmann_json)
add_dependencies(deviation_cli_test trident deviation_report)
