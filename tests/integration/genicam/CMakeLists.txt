if(NOT TARGET trident_genicam)
    return()
endif()
# One Aravis fake GigE Vision camera serving frames rendered by the image simulator (test helper).
find_package(PkgConfig REQUIRED)
pkg_check_modules(TRIDENT_FAKECAM_GLIB REQUIRED IMPORTED_TARGET gio-2.0 gobject-2.0 glib-2.0)
add_executable(genicam_fake_camera fake_camera.cpp)
target_include_directories(genicam_fake_camera SYSTEM PRIVATE ${TRIDENT_ARAVIS_INCLUDE_DIR})
target_link_libraries(genicam_fake_camera PRIVATE trident_image_simulation ${TRIDENT_ARAVIS_LIBRARY} PkgConfig::TRIDENT_FAKECAM_GLIB)
set_target_properties(genicam_fake_camera PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bin)
trident_own_target(genicam_fake_camera)

trident_add_test(genicam_rig_test LABEL integration SOURCES genicam_rig_test.cpp
    LIBS trident_kernel trident_image_simulation trident_config nlohmann_json::nlohmann_json
    # Real-time streaming of three cameras: alone on the machine, so other tests do not steal its frame slots.
    PROPERTIES RUN_SERIAL TRUE)
add_dependencies(genicam_rig_test genicam_cameras trinocular_nir_tracker genicam_fake_camera)
target_compile_definitions(genicam_rig_test PRIVATE
    GENICAM_FAKE_CAMERA="$<TARGET_FILE:genicam_fake_camera>"
    GENICAM_SCENE="${CMAKE_CURRENT_SOURCE_DIR}/scene.json")
