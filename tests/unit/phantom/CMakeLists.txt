find_package(DCMTK REQUIRED)
trident_add_test(phantom_test LABEL unit
    SOURCES phantom_geometry_test.cpp phantom_truth_test.cpp phantom_dicom_test.cpp
    LIBS trident_phantom DCMTK::dcmdata)
