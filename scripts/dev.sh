#!/usr/bin/env bash
# One entry point for a fresh Debian 12 machine:
#   scripts/dev.sh main   install what is missing, build, run the main job
#   scripts/dev.sh test   install what is missing, build, run every test in Release, then the unit,
#                         integration and fuzz suites under ASan+UBSan (every library, plugin and the CLI)
set -euo pipefail
cd "$(dirname "$0")/.."
what=${1:-}
case "$what" in main|test) ;; *) echo "usage: scripts/dev.sh main|test" >&2; exit 2 ;; esac

bash scripts/bootstrap.sh
export CCACHE_DIR=${CCACHE_DIR:-$HOME/.cache/ccache}
export CCACHE_MAXSIZE=${CCACHE_MAXSIZE:-5G}
# Relative paths in the cache key: clones in other folders (CI) reuse each other's objects.
export CCACHE_BASEDIR=$PWD CCACHE_NOHASHDIR=1

# build PRESET [TARGET]
build() {
    mkdir -p build
    cmake --preset "$1" > "build/$1.configure.log" 2>&1 || { cat "build/$1.configure.log"; exit 1; }
    cmake --build --preset "$1" ${2:+--target "$2"}
}

if [ "$what" = main ]; then
    build default
    # The main job: the simulated phantom experiment (paper section 3) with its defaults.
    exec build/default/bin/trident simulate experiment --out build/experiment
fi

build default
ctest --preset default -j "$(nproc)"
# The sanitizer stage builds what those suites need, not the app's Qt widgets nor the gui and e2e harnesses
# (CMake target trident_sanitizer_stage); `ctest --preset asan` after a full asan build runs every suite.
build asan trident_sanitizer_stage
ctest --preset asan -j "$(nproc)" -L '^(unit|integration|fuzz)$'

