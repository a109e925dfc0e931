#!/usr/bin/env bash
# Coverage-guided fuzzing of Trident's readers with libFuzzer (docs/fuzzing.md).
#
#   scripts/fuzz.sh [TARGET] [--time S] [--json] [--list]
#
# Configures and builds the `fuzz` preset (clang-14, ASan + UBSan) when needed, then runs a campaign of S
# seconds (default 60) per target, one target at a time: all targets, or TARGET alone. Each campaign keeps
# its corpus in build/fuzz/campaigns/<target>/corpus (seeded from the generated seeds and
# tests/fuzz/regressions/<target>) and writes what it finds to build/fuzz/campaigns/<target>/artifacts/
# (crash-*, leak-*, timeout-*, oom-*). After a finding the campaign restarts for the time left, so one run
# can report several. With --json, one JSON object per target on stdout:
#   {"target", "executions", "crashes", "leaks", "timeouts", "ooms", "coverage" (edges, libFuzzer's cov:),
#    "corpus", "seconds", "artifacts"}
# Exit status: 0 when no campaign found anything, 1 when one did, 2 for bad usage.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
export CCACHE_DIR=${CCACHE_DIR:-$HOME/.cache/ccache} CCACHE_BASEDIR=$PWD CCACHE_NOHASHDIR=1
build=build/fuzz
seconds=60
json=0
list=0
target=""
usage() { sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; }
while [[ $# -gt 0 ]]; do
    case "$1" in
        --time) [[ $# -ge 2 ]] || { usage >&2; exit 2; }; seconds=$2; shift 2 ;;
        --time=*) seconds=${1#--time=}; shift ;;
        --json) json=1; shift ;;
        --list) list=1; shift ;;
        -h|--help) usage; exit 0 ;;
        -*) echo "fuzz.sh: unknown option $1" >&2; usage >&2; exit 2 ;;
        *) [[ -z "$target" ]] || { echo "fuzz.sh: one TARGET at most" >&2; exit 2; }; target=$1; shift ;;
    esac
done
[[ "$seconds" =~ ^[0-9]+$ && "$seconds" -gt 0 ]] || { echo "fuzz.sh: --time needs a positive number of seconds" >&2; exit 2; }

# The targets, as tests/fuzz/CMakeLists.txt declares them (name and dictionary).
declare -A dict
while read -r name d; do
    dict[$name]=$d
done < <(sed -n 's/^trident_add_fuzz_target(\([a-z_0-9]*\)\( DICT \([a-z.]*\)\)\{0,1\}.*/\1 \3/p' tests/fuzz/CMakeLists.txt)
mapfile -t all < <(sed -n 's/^trident_add_fuzz_target(\([a-z_0-9]*\).*/\1/p' tests/fuzz/CMakeLists.txt)
if [[ $list == 1 ]]; then printf '%s\n' "${all[@]}"; exit 0; fi
if [[ -n "$target" ]]; then
    [[ -v "dict[$target]" ]] || { echo "fuzz.sh: unknown target '$target' (try --list)" >&2; exit 2; }
    targets=("$target")
    build_targets=("fuzz_$target")
else
    targets=("${all[@]}")
    build_targets=(trident_fuzz_all)
fi

log() { if [[ $json == 1 ]]; then echo "$@" >&2; else echo "$@"; fi; }
# Configure when there is no build yet, or when its cache still leaves components out (an older
# configure with TRIDENT_EXCLUDE_COMPONENTS; the preset clears it).
if [[ ! -f $build/build.ninja ]] || grep -q '^TRIDENT_EXCLUDE_COMPONENTS:STRING=.' "$build/CMakeCache.txt" 2>/dev/null; then
    log "configuring the fuzz preset in $build"
    cmake --preset fuzz >&2
fi
log "building ${build_targets[*]}"
cmake --build "$build" -j2 --target "${build_targets[@]}" >&2

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
found_any=0
for t in "${targets[@]}"; do
    work=$build/campaigns/$t
    mkdir -p "$work/corpus" "$work/artifacts"
    inputs=("$work/corpus" "$build/tests/fuzz/seeds/$t")
    [[ $t == igtl_message ]] && inputs+=("$build/tests/fuzz/seeds-igtl")
    [[ -d tests/fuzz/regressions/$t ]] && inputs+=("tests/fuzz/regressions/$t")
    args=(-timeout=1 -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$work/artifacts/")
    [[ -n "${dict[$t]}" ]] && args+=(-dict="tests/fuzz/dict/${dict[$t]}")
    before=$(ls "$work/artifacts" | sort)
    : >"$work/fuzz.log"
    start=$(date +%s)
    executions=0
    restarts=0
    log "fuzzing $t for ${seconds}s (log: $work/fuzz.log)"
    while :; do
        left=$((seconds - ($(date +%s) - start)))
        [[ $left -gt 0 && $restarts -lt 25 ]] || break
        rc=0
        "$build/tests/fuzz/bin/fuzz_$t" "${args[@]}" -max_total_time="$left" "${inputs[@]}" >>"$work/fuzz.log" 2>&1 || rc=$?
        n=$(sed -n 's/^stat::number_of_executed_units: *\([0-9]*\)/\1/p' "$work/fuzz.log" | tail -1)
        executions=$((executions + ${n:-0}))
        sed -i 's/^stat::number_of_executed_units:/stat::counted_executed_units:/' "$work/fuzz.log"
        [[ $rc == 0 ]] && break
        restarts=$((restarts + 1))
    done
    elapsed=$(($(date +%s) - start))
    new=$(comm -13 <(echo "$before") <(ls "$work/artifacts" | sort) | grep -v '^$' || true)
    count() { grep -c "^$1-" <<<"$new" || true; }
    crashes=$(count crash); leaks=$(count leak); timeouts=$(count timeout); ooms=$(count oom)
    coverage=$(grep -o 'cov: [0-9]*' "$work/fuzz.log" | tail -1 | grep -o '[0-9]*' || echo 0)
    corpus=$(ls "$work/corpus" | wc -l)
    [[ $((crashes + leaks + timeouts + ooms)) -gt 0 ]] && found_any=1
    if [[ $json == 1 ]]; then
        arts=""
        [[ -n "$new" ]] && arts=$(sed 's/.*/"&"/' <<<"$new" | paste -sd, -)
        printf '{"target": "%s", "executions": %d, "crashes": %d, "leaks": %d, "timeouts": %d, "ooms": %d, "coverage": %d, "corpus": %d, "seconds": %d, "artifacts": [%s]}\n' \
            "$t" "$executions" "$crashes" "$leaks" "$timeouts" "$ooms" "${coverage:-0}" "$corpus" "$elapsed" "$arts"
    else
        echo "  $t: $executions executions, coverage $coverage edges, corpus $corpus, ${elapsed}s;" \
             "crashes $crashes, leaks $leaks, timeouts $timeouts, ooms $ooms"
        [[ -n "$new" ]] && sed "s|^|    $work/artifacts/|" <<<"$new"
    fi
done
exit $found_any
