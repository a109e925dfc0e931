add_library(trident_kernel SHARED
    src/events.cpp
    src/logging.cpp
    src/paths.cpp
    src/plugin_registry.cpp
    src/roles.cpp
    src/sha256.cpp
    src/session.cpp
    src/site_config.cpp
    src/tracking_monitor.cpp)
add_library(Trident::kernel ALIAS trident_kernel)
target_include_directories(trident_kernel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trident_kernel
    PUBLIC trident_sdk trident_config trident_frame_io
    PRIVATE Boost::headers OpenSSL::Crypto spdlog::spdlog ${CMAKE_DL_LIBS})
target_compile_definitions(trident_kernel PRIVATE BOOST_DLL_USE_STD_FS
    TRIDENT_SOURCE_RESOURCE_DIR="${PROJECT_SOURCE_DIR}/resources"
    TRIDENT_BUILD_PLUGIN_DIR="${TRIDENT_PLUGIN_OUTPUT_DIR}")
target_link_libraries(trident_kernel PUBLIC spdlog::spdlog)
trident_own_target(trident_kernel)
