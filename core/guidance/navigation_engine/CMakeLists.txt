# The navigation engine: the one per-frame loop (tracker, monitor, navigator, sinks, session log, stale
# policy) on its own thread, publishing snapshots to the front ends (`trident run`, the clinical app).
add_library(trident_navigation_engine SHARED src/engine.cpp)
add_library(Trident::navigation_engine ALIAS trident_navigation_engine)
target_include_directories(trident_navigation_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trident_navigation_engine PUBLIC trident_sdk trident_kernel trident_navigation Threads::Threads)
trident_own_target(trident_navigation_engine)
