# Trinocular epipolar matching (eqs. 7-8) with point transfer on collinear rigs, and triangulation.
add_library(trident_matching SHARED src/trinocular_matcher.cpp)
add_library(Trident::matching ALIAS trident_matching)
target_include_directories(trident_matching PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trident_matching PUBLIC trident_camera trident_triangulation)
trident_own_target(trident_matching)
