# Multi-view triangulation (DLT + Gauss-Newton on distorted pixels), precision bounds, view transfer.
add_library(trident_triangulation SHARED src/triangulate.cpp src/crlb.cpp src/transfer.cpp)
add_library(Trident::triangulation ALIAS trident_triangulation)
target_include_directories(trident_triangulation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trident_triangulation PUBLIC trident_camera)
trident_own_target(trident_triangulation)
