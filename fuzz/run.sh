#!/usr/bin/env bash
# Seeds and runs every fuzz target, one after the other.
#   fuzz/run.sh [SECONDS] [TARGET...]   (default: 180 seconds each, every target)
# Needs a nightly toolchain and cargo-fuzz (cargo +nightly install cargo-fuzz --locked).
# Seeds come from ../shared/maps (set MAPS=dir to use another folder; it is optional)
# plus crafted files; each target's corpus grows in fuzz/corpus/<target>, findings go
# to fuzz/artifacts/<target>, logs to fuzz/logs/<target>.log. Each run has a memory
# limit of 2 GiB (-rss_limit_mb=2048, also the largest single allocation) and counts a
# single input running over 10 seconds as a hang. Leak detection is off: the OpenEXR
# decoder starts a thread pool per file whose last thread can outlive the process's
# exit, which LeakSanitizer reports as a leak of about 120 bytes at exit.
set -u
cd "$(dirname "$0")"
SECONDS_EACH=${1:-180}
shift || true
TARGETS=("$@")
if [ ${#TARGETS[@]} -eq 0 ]; then
    TARGETS=(png8 png16 jpeg tga exr height color parse builtin env mesh)
fi
MAPS=${MAPS:-../../shared/maps}
[ -d "$MAPS" ] || MAPS=../shared/maps
export RAYON_NUM_THREADS=1

# The seeding program needs no sanitizers: built like the workspace, into its target.
SEED_TARGET=${SEED_TARGET:-../target}
nice cargo build --quiet --no-default-features --features seed --bin seed --target-dir "$SEED_TARGET" || exit 1
rm -rf seeds
if [ -d "$MAPS" ]; then
    "$SEED_TARGET"/debug/seed seeds "$MAPS" || exit 1
else
    echo "no maps folder ($MAPS): crafted seeds only"
    "$SEED_TARGET"/debug/seed seeds || exit 1
fi
# One build of every target (release, debug assertions, AddressSanitizer), then the
# binaries are run directly. NO_BUILD=1 runs the binaries already built.
if [ -z "${NO_BUILD:-}" ]; then
    nice cargo +nightly fuzz build || exit 1
fi
BIN=target/x86_64-unknown-linux-gnu/release

mkdir -p logs
SUMMARY=()
for t in "${TARGETS[@]}"; do
    mkdir -p "corpus/$t" "artifacts/$t"
    before=$(ls "artifacts/$t" | wc -l)
    start=$(date +%s)
    nice "$BIN/$t" "corpus/$t" "seeds/$t" -artifact_prefix="artifacts/$t/" \
        -max_total_time="$SECONDS_EACH" -rss_limit_mb=2048 -timeout=10 -detect_leaks=0 \
        -print_final_stats=1 >"logs/$t.log" 2>&1
    rc=$?
    took=$(( $(date +%s) - start ))
    execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "logs/$t.log" | tail -1 | grep -o '[0-9]*$')
    corpus=$(ls "corpus/$t" | wc -l)
    found=$(( $(ls "artifacts/$t" | wc -l) - before ))
    line=$(printf '%-8s %5ss  execs %-9s corpus %-5s new findings %s  (exit %s)' \
        "$t" "$took" "${execs:-?}" "$corpus" "$found" "$rc")
    echo "$line"
    SUMMARY+=("$line")
done
echo
echo "summary ($SECONDS_EACH s each):"
printf '%s\n' "${SUMMARY[@]}"
