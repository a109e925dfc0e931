# Image-level simulation of the trinocular rig: rendered frame triplets with ground truth, scenes.
add_library(trident_image_simulation SHARED src/image_simulator.cpp src/scene.cpp src/target_renderer.cpp
    src/wand_renderer.cpp)
add_library(Trident::image_simulation ALIAS trident_image_simulation)
target_include_directories(trident_image_simulation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trident_image_simulation PUBLIC trident_sdk trident_camera trident_simulation trident_config)
trident_own_target(trident_image_simulation)
