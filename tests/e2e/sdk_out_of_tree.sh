#!/usr/bin/env bash
# Installs Trident, builds the SDK's example plugin out of tree against the installed package,
# then checks that `trident plugins` lists it and `trident run` streams its poses.
set -euo pipefail
build=$1 source=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
test -f "$work/prefix/lib/cmake/Trident/TridentConfig.cmake"
test -f "$work/prefix/include/trident/sdk/sdk.hpp"

cmake -S "$source/sdk/examples/example_tracker" -B "$work/example" -G Ninja \
    -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release > "$work/configure.log"
grep -q "Trident plugin ABI version $(sed -n 's/.*kPluginAbiVersion = \([0-9]*\).*/\1/p' "$source/sdk/include/trident/sdk/version.hpp")\$" "$work/configure.log" \
    || { echo "TRIDENT_PLUGIN_ABI_VERSION of the installed package differs from kPluginAbiVersion"; cat "$work/configure.log"; exit 1; }
cmake --build "$work/example" > "$work/build.log"
test -f "$work/example/example_tracker.so"

for trident in "$build/bin/trident" "$work/prefix/bin/trident"; do
    listing=$("$trident" plugins --json --plugin-dir "$work/example")
    grep -q '"name": "example_tracker"' <<< "$listing" || { echo "example_tracker not listed by $trident"; echo "$listing"; exit 1; }
    grep -q '"name": "simulated_tracker"' <<< "$listing" || { echo "bundled plugins not found by $trident"; exit 1; }
done

cat > "$work/site.json" <<JSON
{
  "site": "third-party tracker",
  "plugins": {"dirs": ["$work/example"], "load": ["example_tracker"]},
  "tracker": {"plugin": "example_tracker", "params": {"rate_hz": 40, "radius_mm": 30}},
  "tools": ["$source/resources/tools/handpiece_t.json", "$source/resources/tools/reference_jaw.json"],
  "logging": {"dir": "$work/logs"}
}
JSON
out=$("$work/prefix/bin/trident" run "$work/site.json" --headless --duration 2.5 --json 2>"$work/run.err")
echo "$out"
lines=$(grep -c '"status":"OK"' <<< "$out" || true)
[ "$lines" -ge 2 ] || { echo "expected two status lines with tools OK"; cat "$work/run.err"; exit 1; }
grep -q '"name":"reference"' <<< "$out" || { echo "reference tool not streamed"; exit 1; }
grep -q "loaded plugin example_tracker 1.0.0" "$work/run.err" || { echo "plugin load not logged"; cat "$work/run.err"; exit 1; }
echo "sdk out-of-tree: OK"
