find_package(DCMTK REQUIRED CONFIG)
trident_add_test(dicom_test LABEL unit SOURCES series_test.cpp real_data_test.cpp
    LIBS trident_dicom DCMTK::dcmdata DCMTK::dcmjpeg DCMTK::dcmjpls DCMTK::ofstd)
trident_add_test(dicom_corpus_test LABEL unit SOURCES corpus_test.cpp LIBS trident_dicom)
