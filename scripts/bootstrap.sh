#!/usr/bin/env bash
# Installs exactly the Debian 12 packages Trident needs that this machine lacks.
set -euo pipefail

packages=(
    # toolchain
    g++ cmake ninja-build pkg-config ccache git python3
    # libraries
    libeigen3-dev libboost-dev nlohmann-json3-dev libcli11-dev libspdlog-dev libfmt-dev libssl-dev
    libopencv-dev libopencv-contrib-dev libdcmtk-dev libceres-dev
    # clinical GUI (Qt 5 + VTK 9) and its tests under a virtual X server with Mesa's software renderer
    qtbase5-dev libqt5opengl5-dev libvtk9-dev libvtk9-qt-dev xvfb xauth libgl1-mesa-dri qtmultimedia5-dev libqt5multimedia5-plugins
    # OpenIGTLink streaming; GenICam cameras through Aravis (fake GigE Vision cameras in a network namespace)
    libopenigtlink-dev libaravis-dev aravis-tools iproute2
    # DICOM robustness corpus (the test files of pydicom)
    python3-pydicom
    # tests and benchmarks
    libgtest-dev libgmock-dev libbenchmark-dev
    # image registration and segmentation (trace registration, post-operative evaluation)
    libinsighttoolkit5-dev
    # coverage-guided fuzzing (libFuzzer)
    clang-14
)

missing=()
for p in "${packages[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
        missing+=("$p")
    fi
done
if [ ${#missing[@]} -eq 0 ]; then
    echo "bootstrap: all ${#packages[@]} packages present"
    exit 0
fi
echo "bootstrap: installing ${missing[*]}"
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
