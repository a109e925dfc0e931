# Tool identification (interpretation tree on inter-marker distances), weighted rigid fit (Kabsch
# without scale), FRE, status rules, tip/axis with first-order covariance; tool-set validation.
add_library(trident_tool_identification SHARED
    src/rigid_fit.cpp src/tool_set_validation.cpp src/identification.cpp)
add_library(Trident::tool_identification ALIAS trident_tool_identification)
target_include_directories(trident_tool_identification PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trident_tool_identification PUBLIC trident_sdk)
trident_own_target(trident_tool_identification)
