#!/usr/bin/env bash
# Soak test of `trident run` with the OpenIGTLink server and the PLUS recorder (docs/igt.md, "Soak").
#
#   scripts/soak.sh [--minutes M] [--json] [--build DIR]
#
# Configures a Release build in build/soak when there is none (or DIR, an existing build folder of this tree),
# builds what the soak needs (trident, simulated_tracker, openigtlink_server, plus_recorder, soak_driver), then
# runs tests/soak/soak_driver for M minutes (default 30): `trident run` at 300 Hz while loopback OpenIGTLink
# clients read, reconnect, stall, send garbage and churn. Checked: VmRSS within 5 % after warm-up, no
# descriptor growth, no frame dropped to a reading client, the recording readable with every frame.
# The driver's progress (a line a minute) and summary go to stderr. Its JSON figures go to stdout with --json;
# without, to <build>/soak-<date>.json, named at the end.
# Exit status: 0 when every target is met, 1 when one is missed (named on stderr), 2 for bad usage, 3 when the
# soak could not be set up.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
export CCACHE_DIR=${CCACHE_DIR:-$HOME/.cache/ccache} CCACHE_BASEDIR=$PWD CCACHE_NOHASHDIR=1
build=build/soak
minutes=30
json=0
usage() { sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; }
while [[ $# -gt 0 ]]; do
    case "$1" in
        --minutes) [[ $# -ge 2 ]] || { usage >&2; exit 2; }; minutes=$2; shift 2 ;;
        --minutes=*) minutes=${1#--minutes=}; shift ;;
        --build) [[ $# -ge 2 ]] || { usage >&2; exit 2; }; build=$2; shift 2 ;;
        --build=*) build=${1#--build=}; shift ;;
        --json) json=1; shift ;;
        -h|--help) usage; exit 0 ;;
        *) echo "soak.sh: unknown argument $1" >&2; usage >&2; exit 2 ;;
    esac
done
if ! [[ "$minutes" =~ ^[0-9]+$ && "$minutes" -gt 0 ]]; then
    echo "soak.sh: --minutes needs a positive whole number" >&2
    exit 2
fi

log() { if [[ $json == 1 ]]; then echo "$@" >&2; else echo "$@"; fi; }
if [[ ! -f $build/build.ninja ]]; then
    log "configuring a Release build in $build"
    cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DTRIDENT_EXCLUDE_COMPONENTS="trident_gui;fuzz" >&2
fi
log "building the soak in $build"
cmake --build "$build" -j2 --target trident simulated_tracker openigtlink_server plus_recorder soak_driver >&2

seconds=$((minutes * 60))
log "soaking for $minutes min"
if [[ $json == 1 ]]; then
    exec "$build/tests/bin/soak_driver" --duration "$seconds"
fi
out=$build/soak-$(date +%Y%m%d-%H%M%S).json
rc=0
"$build/tests/bin/soak_driver" --duration "$seconds" >"$out" || rc=$?
echo "figures: $out"
exit $rc
