# The stable public contract: headers only, depending on Eigen, nlohmann-json and the standard library.
add_library(trident_sdk INTERFACE)
add_library(Trident::sdk ALIAS trident_sdk)
target_include_directories(trident_sdk INTERFACE
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(trident_sdk INTERFACE Eigen3::Eigen nlohmann_json::nlohmann_json)
target_compile_features(trident_sdk INTERFACE cxx_std_20)
set_target_properties(trident_sdk PROPERTIES EXPORT_NAME sdk)

# The plugin ABI version, read from the header that defines it.
file(STRINGS include/trident/sdk/version.hpp abi_line REGEX "kPluginAbiVersion = [0-9]+")
string(REGEX MATCH "kPluginAbiVersion = ([0-9]+)" _ "${abi_line}")
set(TRIDENT_PLUGIN_ABI_VERSION ${CMAKE_MATCH_1})

include(CMakePackageConfigHelpers)
set(TRIDENT_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/Trident)
install(DIRECTORY include/trident DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS trident_sdk EXPORT TridentTargets)
install(EXPORT TridentTargets NAMESPACE Trident:: DESTINATION ${TRIDENT_CMAKE_INSTALL_DIR})
configure_package_config_file(cmake/TridentConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/TridentConfig.cmake
    INSTALL_DESTINATION ${TRIDENT_CMAKE_INSTALL_DIR}
    PATH_VARS TRIDENT_PLUGIN_INSTALL_DIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/TridentConfigVersion.cmake
    VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES
    ${CMAKE_CURRENT_BINARY_DIR}/TridentConfig.cmake
    ${CMAKE_CURRENT_BINARY_DIR}/TridentConfigVersion.cmake
    cmake/TridentPlugin.cmake
    DESTINATION ${TRIDENT_CMAKE_INSTALL_DIR})
install(DIRECTORY examples/ DESTINATION ${CMAKE_INSTALL_DATADIR}/trident/sdk-examples)
