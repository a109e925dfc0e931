# Synthetic CBCT jaw phantom (paper sections 2.2, 3): volume, ground truth, DICOM CT series writer,
# and the fiducial layout of the U-type locating tube.
find_package(DCMTK REQUIRED)
add_library(trident_phantom SHARED src/phantom.cpp src/dicom_writer.cpp src/truth_json.cpp src/trace.cpp
    src/postop.cpp)
add_library(Trident::phantom ALIAS trident_phantom)
target_include_directories(trident_phantom PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trident_phantom PUBLIC trident_sdk trident_config nlohmann_json::nlohmann_json
    PRIVATE DCMTK::dcmdata)
trident_own_target(trident_phantom)
