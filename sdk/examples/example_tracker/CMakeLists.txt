# An example tracker plugin, built out of tree against an installed Trident SDK:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<trident prefix> && cmake --build build
#   trident plugins --plugin-dir build
cmake_minimum_required(VERSION 3.25)
project(example_tracker LANGUAGES CXX)

find_package(Trident 0.3 REQUIRED)
message(STATUS "Trident plugin ABI version ${TRIDENT_PLUGIN_ABI_VERSION}")
find_package(nlohmann_json 3.10 REQUIRED)

trident_sdk_add_plugin(example_tracker example_tracker.cpp)
target_link_libraries(example_tracker PRIVATE nlohmann_json::nlohmann_json)
target_compile_options(example_tracker PRIVATE -Wall -Wextra -Wpedantic)
