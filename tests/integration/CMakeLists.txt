trident_add_test(plugin_loader_test LABEL integration SOURCES plugin_loader_test.cpp LIBS trident_kernel)
add_dependencies(plugin_loader_test good_fixture no_entry_points wrong_abi throws_on_create throws_on_configure
    descriptor_throws name_mismatch simulated_tracker)
trident_add_test(cli_test LABEL integration SOURCES cli_test.cpp LIBS trident_kernel)
add_dependencies(cli_test trident simulated_tracker trinocular_nir_tracker frame_folder dicom_cbct_loader
    fiducial_registration implant_planner deviation_report good_fixture throws_on_configure throws_on_create)
trident_add_test(tracking_cli_test LABEL integration SOURCES tracking_cli_test.cpp LIBS trident_kernel)
add_dependencies(tracking_cli_test trident)
trident_add_test(calibrate_cli_test LABEL integration SOURCES calibrate_cli_test.cpp
    LIBS trident_kernel trident_instrument_calibration)
add_dependencies(calibrate_cli_test trident)
# CLI tests of the patient-side and calibration components, one folder each.
foreach(component dicom phantom registration planning deviation camera_calibration navigation)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
        add_subdirectory(${component})
    endif()
endforeach()
