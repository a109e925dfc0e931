trident_add_test(plugin_loader_test LABEL integration SOURCES plugin_loader_test.cpp LIBS trident_kernel)
add_dependencies(plugin_loader_test good_fixture no_entry_points wrong_abi throws_on_create throws_on_configure
    descriptor_throws name_mismatch simulated_tracker)
trident_add_test(roles_test LABEL integration SOURCES roles_test.cpp LIBS trident_kernel)
add_dependencies(roles_test lax_registration fiducial_registration dicom_cbct_loader implant_planner deviation_report
    instrument_file simulated_tracker)
trident_add_test(cli_test LABEL integration SOURCES cli_test.cpp LIBS trident_kernel)
# Every plugin the build makes must be listed by `trident plugins`.
get_property(built_plugins GLOBAL PROPERTY TRIDENT_PLUGINS)
string(REPLACE ";" "," built_plugins_csv "${built_plugins}")
target_compile_definitions(cli_test PRIVATE TRIDENT_BUILT_PLUGINS="${built_plugins_csv}" TRIDENT_VERSION_STRING="${PROJECT_VERSION}")
add_dependencies(cli_test trident ${built_plugins} good_fixture throws_on_configure throws_on_create)
trident_add_test(tracking_cli_test LABEL integration SOURCES tracking_cli_test.cpp LIBS trident_kernel)
add_dependencies(tracking_cli_test trident)
trident_add_test(calibrate_cli_test LABEL integration SOURCES calibrate_cli_test.cpp
    LIBS trident_kernel trident_instrument_calibration)
add_dependencies(calibrate_cli_test trident)
trident_add_test(clock_jump_test LABEL integration SOURCES clock_jump_test.cpp)
target_compile_definitions(clock_jump_test PRIVATE TRIDENT_CLOCK_JUMP_SHIM="$<TARGET_FILE:clock_jump>")
add_dependencies(clock_jump_test trident clock_jump simulated_tracker)
# One folder per component.
trident_add_component_dirs()
