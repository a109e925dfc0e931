# GenICam cameras through Aravis (USB3 Vision, GigE Vision): camera rig with reconnection, the
# Aravis-free triplet assembler, pixel conversion, settings and statistics.
# Aravis's pkg-config file needs libusb-1.0's (libusb-1.0-0-dev), so Aravis itself is found directly.
find_package(PkgConfig REQUIRED)
pkg_check_modules(TRIDENT_GLIB IMPORTED_TARGET gio-2.0 gobject-2.0 glib-2.0)
find_path(ARAVIS_INCLUDE_DIR arv.h PATH_SUFFIXES aravis-0.8)
find_library(ARAVIS_LIBRARY NAMES aravis-0.8)
if(NOT TRIDENT_GLIB_FOUND OR NOT ARAVIS_INCLUDE_DIR OR NOT ARAVIS_LIBRARY)
    message(WARNING "Aravis 0.8 (libaravis-dev) not found: trident_genicam and the genicam_cameras plugin are not built")
    return()
endif()

add_library(trident_genicam SHARED
    src/triplet_assembler.cpp src/pixels.cpp src/settings_json.cpp src/statistics.cpp src/camera_rig.cpp)
add_library(Trident::genicam ALIAS trident_genicam)
target_include_directories(trident_genicam PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(trident_genicam SYSTEM PRIVATE ${ARAVIS_INCLUDE_DIR})
target_link_libraries(trident_genicam PUBLIC trident_sdk trident_config
    PRIVATE ${ARAVIS_LIBRARY} PkgConfig::TRIDENT_GLIB Threads::Threads nlohmann_json::nlohmann_json)
# Never unloaded (nor Aravis with it): GObject types cannot be registered twice in a process, so a
# site reopening the genicam_cameras plugin after it was unloaded would deadlock in Aravis's type setup.
target_link_options(trident_genicam PRIVATE -Wl,-z,nodelete)
trident_own_target(trident_genicam)
# For the fake-camera test helper (tests/integration/genicam), which serves frames through Aravis.
set(TRIDENT_ARAVIS_INCLUDE_DIR ${ARAVIS_INCLUDE_DIR} CACHE INTERNAL "")
set(TRIDENT_ARAVIS_LIBRARY ${ARAVIS_LIBRARY} CACHE INTERNAL "")
