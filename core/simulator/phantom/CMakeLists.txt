# Synthetic CBCT jaw phantom (paper sections 2.2, 3): volume, ground truth, DICOM CT series writer,
# and the fiducial layout of the U-type locating tube. ITK (the scanner's blur) is private and confined
# to src/scanner_blur.cpp.
find_package(DCMTK REQUIRED)
find_package(ITK REQUIRED COMPONENTS ITKCommon ITKSmoothing)
add_library(trident_phantom SHARED src/phantom.cpp src/dicom_writer.cpp src/truth_json.cpp src/trace.cpp
    src/postop.cpp src/scanner_blur.cpp)
add_library(Trident::phantom ALIAS trident_phantom)
target_include_directories(trident_phantom PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(trident_phantom SYSTEM PRIVATE ${ITK_INCLUDE_DIRS})
target_link_libraries(trident_phantom PUBLIC trident_sdk trident_config nlohmann_json::nlohmann_json
    PRIVATE DCMTK::dcmdata ${ITK_LIBRARIES})
trident_own_target(trident_phantom)
