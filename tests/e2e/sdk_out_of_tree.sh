#!/usr/bin/env bash
# Installs Trident, builds the SDK's example plugins out of tree against the installed package, then
# checks that `trident plugins` lists them, `trident run` streams the tracker's poses, and that a site
# choosing the example registration method gets it in `trident register`, `trident case register` and
# the clinical app (a QA run of trident-gui under Xvfb), with no rebuild.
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

# The registration example, chosen by a site file.
cmake -S "$source/sdk/examples/example_registration" -B "$work/example_reg" -G Ninja \
    -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release > "$work/configure_reg.log"
cmake --build "$work/example_reg" > "$work/build_reg.log"
test -f "$work/example_reg/example_registration.so"
cat > "$work/site_reg.json" <<JSON
{
  "site": "third-party registration",
  "plugins": {"dirs": ["$work/example_reg"]},
  "tracker": {
    "plugin": "simulated_tracker",
    "params": {"rate_hz": 60, "realtime": true, "seed": 1, "noise": {"position_mm": 0.02, "rotation_deg": 0.01},
               "dropout_probability": 0.0, "remote": "qa",
               "motions": [{"tool": "handpiece", "type": "remote", "position": [-60.0, 70.0, 860.0], "rotation_deg": [180, 0, 0]},
                           {"tool": "reference", "type": "static", "position": [40.0, 80.0, 880.0], "rotation_deg": [180, 0, 0]}]}
  },
  "registration": {"methods": [{"plugin": "example_registration", "params": {"min_points": 4}}], "max_fre_mm": 1.0},
  "tools": ["$source/resources/tools/handpiece_t.json", "$source/resources/tools/reference_jaw.json"],
  "logging": {"dir": "$work/logs"}
}
JSON
roles=$("$work/prefix/bin/trident" plugins --site "$work/site_reg.json" --json)
grep -q '"plugin": "example_registration"' <<< "$roles" || { echo "the site's registration role is not listed"; echo "$roles"; exit 1; }
printf '%s\n' "-25,0,0" "-20,18,4" "-6,30,0" "9,29,5" "21,17,-2" > "$work/image.csv"
printf '%s\n' "-30,-6,-7" "-25,12,-3" "-11,24,-7" "4,23,-2" "16,11,-9" > "$work/tracker.csv"
reg=$("$work/prefix/bin/trident" register --site "$work/site_reg.json" --image-points "$work/image.csv" \
    --tracker-points "$work/tracker.csv" --ordered --json)
grep -q '"plugin": "example_registration"' <<< "$reg" || { echo "trident register did not use the site's method"; echo "$reg"; exit 1; }
grep -q '"accepted": true' <<< "$reg" || { echo "the example registration was not accepted"; echo "$reg"; exit 1; }
# The case's earlier steps (register needs load_image and calibrate_instrument).
echo '{"series": {"series_uid": "1.2.3"}}' > "$work/load_image.json"
cat > "$work/instrument.json" <<JSON
{"name": "handpiece-A", "tool": "handpiece", "tip_mm": [0, 0, 120], "axis": [0, 0, 1],
 "drill_model_to_tool": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1], "drill_lengths_mm": []}
JSON
for c in case case3; do
    "$work/prefix/bin/trident" case record "$work/$c" load_image "$work/load_image.json" > /dev/null
    "$work/prefix/bin/trident" case record "$work/$c" calibrate_instrument "$work/instrument.json" > /dev/null
done
"$work/prefix/bin/trident" case register "$work/case" --site "$work/site_reg.json" --image-points "$work/image.csv" \
    --tracker-points "$work/tracker.csv" --ordered > "$work/case.log"
grep -q '"plugin": "example_registration"' "$work/case/register.json" \
    || { echo "trident case did not record the site's method"; cat "$work/case/register.json"; exit 1; }
# Too few points for the example's min_points: refused, nothing recorded.
head -3 "$work/image.csv" > "$work/image3.csv"; head -3 "$work/tracker.csv" > "$work/tracker3.csv"
if "$work/prefix/bin/trident" case register "$work/case3" --site "$work/site_reg.json" --image-points "$work/image3.csv" \
    --tracker-points "$work/tracker3.csv" --ordered 2> "$work/case3.err"; then
    echo "a refused registration was recorded"; exit 1
fi
grep -q "example_registration needs at least 4" "$work/case3.err" || { cat "$work/case3.err"; exit 1; }
test ! -f "$work/case3/register.json"

gui="$work/prefix/bin/trident-gui"
if [ -x "$gui" ] && command -v xvfb-run > /dev/null; then
    # Leaks are gui_app_test's to check (with the X / GL / Qt suppressions of tests/gui/lsan.supp); here the
    # question is which registration method the app used.
    ASAN_OPTIONS="${ASAN_OPTIONS:-}:detect_leaks=0" LIBGL_ALWAYS_SOFTWARE=1 xvfb-run -a -s "-screen 0 1600x1000x24" "$gui" "$work/site_reg.json" --benchmark \
        --case "$work/gui_case" > "$work/gui.out" 2> "$work/gui.err" || { cat "$work/gui.err"; exit 1; }
    grep -q '"plugin": "example_registration"' "$work/gui_case/phantom/register.json" 2>/dev/null \
        || grep -rq '"plugin": "example_registration"' "$work/gui_case" \
        || { echo "the clinical app did not register with the site's method"; ls -R "$work/gui_case"; cat "$work/gui.err"; exit 1; }
else
    echo "sdk out-of-tree: trident-gui or xvfb-run absent; the clinical app's part is skipped"
fi
echo "sdk out-of-tree: OK"
