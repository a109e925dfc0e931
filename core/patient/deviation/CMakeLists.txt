# Deviation report (paper section 3, Fig. 9c, Table 1): entry / exit / angle deviation with depth and
# lateral components, PCA line fit of borehole points, series statistics, reference rows, and the
# JSON / CSV / self-contained HTML report (inline SVG plots).
add_library(trident_deviation SHARED src/deviation.cpp src/svg.cpp src/report.cpp src/input.cpp)
add_library(Trident::deviation ALIAS trident_deviation)
target_include_directories(trident_deviation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trident_deviation PUBLIC trident_sdk trident_config nlohmann_json::nlohmann_json)
trident_own_target(trident_deviation)
