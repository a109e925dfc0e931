find_package(DCMTK REQUIRED CONFIG)
trident_add_test(dicom_cli_test LABEL integration SOURCES dicom_cli_test.cpp
    LIBS trident_kernel nlohmann_json::nlohmann_json DCMTK::dcmdata DCMTK::ofstd)
add_dependencies(dicom_cli_test trident dicom_cbct_loader)
