# An example registration plugin, built out of tree against an installed Trident SDK:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<trident prefix> && cmake --build build
#   site.json: "plugins": {"dirs": ["build"]}, "registration": {"methods": [{"plugin": "example_registration"}]}
cmake_minimum_required(VERSION 3.25)
project(example_registration LANGUAGES CXX)

find_package(Trident 0.3 REQUIRED)
message(STATUS "Trident plugin ABI version ${TRIDENT_PLUGIN_ABI_VERSION}")

trident_sdk_add_plugin(example_registration example_registration.cpp)
target_compile_options(example_registration PRIVATE -Wall -Wextra -Wpedantic)
