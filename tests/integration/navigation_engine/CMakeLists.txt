# The navigation engine over real plugins (simulator, OpenIGTLink server, PLUS recorder) and a broken one.
# engine_fixture.so: a tracker whose nextFrame throws and a sink whose consume throws; stalling_fixture.so:
# a tracker whose nextFrame blocks once. Kept out of the bundled plugin folder.
set(ENGINE_FIXTURE_DIR ${CMAKE_BINARY_DIR}/tests/engine-fixture-plugins)
foreach(fixture engine_fixture stalling_fixture)
    add_library(${fixture} MODULE ${fixture}.cpp)
    target_link_libraries(${fixture} PRIVATE trident_sdk)
    set_target_properties(${fixture} PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${ENGINE_FIXTURE_DIR}
        CXX_VISIBILITY_PRESET hidden)
    trident_own_target(${fixture})
endforeach()

trident_add_test(navigation_engine_test LABEL integration SOURCES engine_test.cpp
    LIBS trident_navigation_engine trident_igt)
target_compile_definitions(navigation_engine_test PRIVATE TRIDENT_ENGINE_FIXTURE_DIR="${ENGINE_FIXTURE_DIR}")
add_dependencies(navigation_engine_test engine_fixture stalling_fixture trident simulated_tracker openigtlink_server plus_recorder)

# The clinical app's model (TrackingService) as a view of the engine, when the app is part of the build.
if(TARGET trident_gui_model)
    trident_add_test(navigation_engine_gui_model_test LABEL integration SOURCES tracking_service_test.cpp
        LIBS trident_gui_model trident_igt)
    add_dependencies(navigation_engine_gui_model_test simulated_tracker openigtlink_server)
endif()
