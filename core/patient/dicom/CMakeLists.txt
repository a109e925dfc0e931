# DICOM CT/CBCT series loading with DCMTK (issue 5): folder scan, series grouping, slice geometry
# checks (tilt, uneven spacing, missing slices, duplicates, mixed orientations), regular LPS volumes in HU.
find_package(DCMTK REQUIRED CONFIG)
add_library(trident_dicom SHARED src/reader.cpp src/geometry.cpp src/series.cpp)
add_library(Trident::dicom ALIAS trident_dicom)
target_include_directories(trident_dicom PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trident_dicom PUBLIC trident_sdk nlohmann_json::nlohmann_json
    PRIVATE DCMTK::dcmdata DCMTK::dcmjpeg DCMTK::dcmjpls DCMTK::ofstd DCMTK::oflog)
trident_own_target(trident_dicom)
