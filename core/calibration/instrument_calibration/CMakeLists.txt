# Instrument calibration (paper section 2.3): pose input, endpoint (pivot) calibration by the
# sphere (eqs. 9-12), algebraic and robust methods, axis calibration and the replacement drill's
# endpoint (eqs. 14-18), drill model calibration (eqs. 19-23), the instrument model file and a
# seeded pivot pose simulator.
add_library(trident_instrument_calibration SHARED
    src/refusal.cpp src/pose_io.cpp src/rotation_spread.cpp src/pivot.cpp src/axis.cpp src/drill.cpp
    src/instrument_file.cpp src/result_json.cpp src/pivot_simulator.cpp)
add_library(Trident::instrument_calibration ALIAS trident_instrument_calibration)
target_include_directories(trident_instrument_calibration PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trident_instrument_calibration PUBLIC trident_sdk trident_config
    PRIVATE trident_tool_identification)
trident_own_target(trident_instrument_calibration)
