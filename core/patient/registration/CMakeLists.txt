# Fiducials and registration (paper section 2.4): bead detection in the image volume, ordering
# against the locating tube's layout, paired-point rigid registration (Umeyama without scale) with
# correspondence search, FRE, outlier flagging and Fitzpatrick's TRE prediction.
add_library(trident_registration SHARED
    src/refusal.cpp src/beads.cpp src/correspondence.cpp src/layout.cpp src/paired.cpp src/point_io.cpp
    src/result_json.cpp)
add_library(Trident::registration ALIAS trident_registration)
target_include_directories(trident_registration PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trident_registration PUBLIC trident_sdk trident_config)
trident_own_target(trident_registration)
