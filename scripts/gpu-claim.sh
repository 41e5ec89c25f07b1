#!/usr/bin/env bash
# The seed's cost claim on a GPU: supersampling's cost curve e(N) and every method's pane
# drawn and timed by the GPU renderer, on the shipped maps, with the GPU sampler's own
# filtering and with EWA against the Gaussian pixel; every report.json in one folder and
# a summary of them. See docs/performance.md, "The claim on a real GPU".
set -euo pipefail

usage() {
    cat <<'EOF'
Usage: scripts/gpu-claim.sh [--quick] [--out DIR] [--bin PATH] [--methods LIST]
                            [--require-hardware] [-- RENDER-ARGS...]

Runs `ndfscope render ... --renderer gpu` (the cost curve and every method's pane as GPU
passes, timed) for each map and lookup below, writes each run's report.json and images to
DIR/RUN/ (its log to DIR/RUN/log.txt), and a summary of all runs to DIR/summary.md.

Runs (the views and flags of docs/perspective.md's GPU measurements):
  bricks256-hardware      assets/maps/adsk_bricks_10_normal_256.exr, --lookup hardware
  bricks256-ewa-gaussian  the same, --lookup ewa --pixel-filter gaussian
  brick2k-hardware        materialx_brick_normal_2k.jpg --dx, --lookup hardware
  brick2k-ewa-gaussian    the same, --lookup ewa --pixel-filter gaussian
  every one with --aniso 16 --renderer gpu --alpha 128 --elevation 15 and
  --methods linear,toksvig,gaussian,lean,sh,vmf; the 256 bricks at --size 256x192
  --distance 4, the 2k brick at --size 384x256 --distance 3; --spp 1024
  --footprint-spp 256 (the reference and the curve up to N = 512).
The 2k brick is read from assets/maps/, else ../shared/maps/; where neither has it, the
script says so and skips its two runs.

Before the runs a 16x16 probe render names the adapter; a software rasteriser (lavapipe,
llvmpipe, SwiftShader: report.json's gpu.software_rasteriser_on_the_cpu) is warned about
loudly, since its "GPU" times are CPU times.

Options:
  --quick             A check of the script, not a measurement: the 256 bricks only (its
                      two runs), --size 64x48 --spp 16 --footprint-spp 16. Under a minute
                      on lavapipe with 2 cores.
  --out DIR           Output folder (default out/gpu-claim); run folders are overwritten.
  --bin PATH          Use this ndfscope binary instead of building one (also NDFSCOPE_BIN).
                      Without either: cargo build --release --locked, then
                      ${CARGO_TARGET_DIR:-target}/release/ndfscope.
  --methods LIST      Methods of every run (default linear,toksvig,gaussian,lean,sh,vmf).
  --require-hardware  Stop (exit 3) after the probe if the adapter is a software
                      rasteriser on the CPU.
  -h, --help          This text.
  -- RENDER-ARGS      Passed to every render after the script's own flags (e.g. --force,
                      --vmf-lobes 4).

A run that exits non-zero stops the script, naming the run; its log is DIR/RUN/log.txt.
The summary is made by python3; without it the summary lists the reports' paths.
Exit status: 0 when every run finished, the failed run's status otherwise, 3 for
--require-hardware on a software rasteriser, 2 for a usage error.
EOF
}

die_usage() {
    echo "gpu-claim: $1 (see --help)" >&2
    exit 2
}

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

quick=0
out=out/gpu-claim
bin=${NDFSCOPE_BIN:-}
methods=linear,toksvig,gaussian,lean,sh,vmf
require_hw=0
extra=()
while [[ $# -gt 0 ]]; do
    case "$1" in
        --quick) quick=1 ;;
        --out)
            [[ $# -ge 2 ]] || die_usage "--out needs a folder"
            out=$2
            shift
            ;;
        --out=*) out=${1#--out=} ;;
        --bin)
            [[ $# -ge 2 ]] || die_usage "--bin needs a path"
            bin=$2
            shift
            ;;
        --bin=*) bin=${1#--bin=} ;;
        --methods)
            [[ $# -ge 2 ]] || die_usage "--methods needs a list"
            methods=$2
            shift
            ;;
        --methods=*) methods=${1#--methods=} ;;
        --require-hardware) require_hw=1 ;;
        -h | --help)
            usage
            exit 0
            ;;
        --)
            shift
            extra=("$@")
            break
            ;;
        *) die_usage "unknown argument '$1'" ;;
    esac
    shift
done
[[ -n "$out" ]] || die_usage "--out is empty"

if [[ -z "$bin" ]]; then
    echo "gpu-claim: building the release binary (cargo build --release --locked)"
    cargo build --release --locked
    bin="${CARGO_TARGET_DIR:-target}/release/ndfscope"
fi
[[ -x "$bin" ]] || {
    echo "gpu-claim: no executable ndfscope at '$bin'" >&2
    exit 2
}

mkdir -p "$out"
runs_tsv="$out/runs.tsv"
printf 'run\tfolder\twall_seconds\tcommand\n' >"$runs_tsv"

now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", b - a }'; }

# A field of a report.json (python3 where there is one, else a grep good enough for
# the flat strings and booleans of the "gpu" block).
report_field() { # FILE BLOCK KEY
    if command -v python3 >/dev/null 2>&1; then
        python3 -c 'import json, sys
v = json.load(open(sys.argv[1])).get(sys.argv[2], {}).get(sys.argv[3])
print("" if v is None else (str(v).lower() if isinstance(v, bool) else v))' "$1" "$2" "$3"
    else
        tr -d '\n' <"$1" | grep -o "\"$2\": *{[^}]*}" | grep -o "\"$3\": *[^,}]*" |
            head -n 1 | sed -e 's/^[^:]*: *//' -e 's/^"//' -e 's/"$//'
    fi
}

# Run one render; a failure stops the script with the run named.
run() { # NAME ARGS...
    local name=$1
    shift
    local dir="$out/$name"
    mkdir -p "$dir"
    local cmd=("$bin" render "$@" --renderer gpu --out "$dir" ${extra[@]+"${extra[@]}"})
    echo
    echo "== $name: ${cmd[*]}"
    local t0 t1 rc=0
    t0=$(now)
    "${cmd[@]}" 2>&1 | tee "$dir/log.txt" || rc=$?
    t1=$(now)
    if [[ $rc -ne 0 ]]; then
        echo "gpu-claim: run '$name' failed (exit status $rc); its log: $dir/log.txt" >&2
        exit "$rc"
    fi
    [[ -f "$dir/report.json" ]] || {
        echo "gpu-claim: run '$name' wrote no $dir/report.json" >&2
        exit 1
    }
    echo "== $name: $(elapsed "$t0" "$t1") s"
    printf '%s\t%s\t%s\t%s\n' "$name" "$dir" "$(elapsed "$t0" "$t1")" "${cmd[*]}" >>"$runs_tsv"
}

start=$(now)

# The adapter first: a tiny render on the GPU renderer, whose report names it.
probe="$out/adapter-probe"
mkdir -p "$probe"
echo "gpu-claim: asking the GPU renderer for its adapter (a 16x16 probe render)"
rc=0
"$bin" render --map builtin:flat@16x16 --size 16x16 --spp 2 --footprint-spp 2 \
    --methods linear --renderer gpu --out "$probe" >"$probe/log.txt" 2>&1 || rc=$?
if [[ $rc -ne 0 || ! -f "$probe/report.json" ]]; then
    cat "$probe/log.txt" >&2
    echo "gpu-claim: run 'adapter-probe' failed (exit status $rc): no GPU adapter for" \
        "the GPU renderer? (Vulkan, Metal or DX12; lavapipe: mesa-vulkan-drivers)" >&2
    exit $((rc == 0 ? 1 : rc))
fi
adapter=$(report_field "$probe/report.json" gpu adapter)
device_type=$(report_field "$probe/report.json" gpu device_type)
driver=$(report_field "$probe/report.json" gpu driver)
software=$(report_field "$probe/report.json" gpu software_rasteriser_on_the_cpu)
echo "gpu-claim: adapter: $adapter ($device_type; driver $driver)"
if [[ "$software" == "true" ]]; then
    cat >&2 <<EOF

  ******************************************************************************
  WARNING: '$adapter' is a SOFTWARE RASTERISER ON THE CPU.
  Every "GPU" time of these runs is a CPU time: its texture units are the CPU and
  a filtered fetch costs what a sample does. These runs do not measure the claim
  on a GPU.
  ******************************************************************************

EOF
    if [[ $require_hw -eq 1 ]]; then
        echo "gpu-claim: --require-hardware: stopping" >&2
        exit 3
    fi
fi

if [[ $quick -eq 1 ]]; then
    quality=(--spp 16 --footprint-spp 16)
    small_size=64x48
    echo "gpu-claim: --quick: 64x48, 16 spp, the 256 bricks only (a check, not a measurement)"
else
    quality=(--spp 1024 --footprint-spp 256)
    small_size=256x192
fi
common=(--aniso 16 --alpha 128 --elevation 15 --methods "$methods")
hardware=(--lookup hardware)
ewa=(--lookup ewa --pixel-filter gaussian)

small=assets/maps/adsk_bricks_10_normal_256.exr
small_view=(--map "$small" --size "$small_size" --distance 4)
run bricks256-hardware "${small_view[@]}" "${common[@]}" "${quality[@]}" "${hardware[@]}"
run bricks256-ewa-gaussian "${small_view[@]}" "${common[@]}" "${quality[@]}" "${ewa[@]}"

skipped=""
if [[ $quick -eq 1 ]]; then
    skipped="the 2k brick (left out by --quick)"
else
    brick=""
    for p in assets/maps/materialx_brick_normal_2k.jpg ../shared/maps/materialx_brick_normal_2k.jpg; do
        if [[ -f "$p" ]]; then
            brick=$p
            break
        fi
    done
    if [[ -z "$brick" ]]; then
        skipped="the 2k brick: materialx_brick_normal_2k.jpg is in neither assets/maps/ nor ../shared/maps/ (../shared $([[ -d ../shared ]] && echo present || echo absent))"
        echo >&2
        echo "gpu-claim: SKIPPING $skipped" >&2
    else
        brick_view=(--map "$brick" --dx --size 384x256 --distance 3)
        run brick2k-hardware "${brick_view[@]}" "${common[@]}" "${quality[@]}" "${hardware[@]}"
        run brick2k-ewa-gaussian "${brick_view[@]}" "${common[@]}" "${quality[@]}" "${ewa[@]}"
    fi
fi

total=$(elapsed "$start" "$(now)")
summary="$out/summary.md"
commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
if [[ -n "$(git status --porcelain --untracked-files=no 2>/dev/null || true)" ]]; then
    commit="$commit (with uncommitted changes)"
fi

if command -v python3 >/dev/null 2>&1; then
    python3 - "$runs_tsv" "$summary" "$commit" "$total" "$quick" "$skipped" <<'PY'
import json
import sys

runs_tsv, summary, commit, total, quick, skipped = sys.argv[1:7]


def ms(s):
    if s is None:
        return "—"
    return f"{s:.2f} s" if s >= 1 else f"{1000 * s:.3g} ms"


def num(x, fmt=".3f"):
    return "—" if x is None else format(x, fmt)


runs = []
with open(runs_tsv) as f:
    next(f)
    for line in f:
        name, folder, wall, cmd = line.rstrip("\n").split("\t", 3)
        with open(f"{folder}/report.json") as r:
            runs.append((name, folder, float(wall), cmd, json.load(r)))

out = []
w = out.append
w("# The cost claim on the GPU renderer")
w("")
w(f"ndfscope {commit}; {'--quick (a check, not a measurement)' if quick == '1' else 'full runs'}; "
  f"{len(runs)} runs in {total} s (with the adapter probe and the summary).")
if skipped:
    w("")
    w(f"**Skipped:** {skipped}.")
software = [n for n, _, _, _, r in runs if r["gpu"].get("software_rasteriser_on_the_cpu")]
if software:
    w("")
    w(f"**WARNING: the adapter of {', '.join(software)} is a software rasteriser on the CPU: "
      "every \"GPU\" time below is a CPU time.**")
w("")
w("| run | adapter | device type | driver | clock | reference (rel. std. error) | footprint error | wall time |")
w("|---|---|---|---|---|---|---|---|")
for name, folder, wall, cmd, r in runs:
    g = r["gpu"]
    ref = r["reference"]
    w(f"| {name} | {g['adapter']} | {g['device_type']} | {g['driver']} | {r['clock']} | "
      f"{ref['spp']} spp ({num(ref.get('rel_std_error'), '.3f')}) | "
      f"{num(r['footprint'].get('rel_rmse'))} | {wall:.1f} s |")

for name, folder, wall, cmd, r in runs:
    w("")
    w(f"## {name}")
    w("")
    w(f"`{cmd}`")
    w("")
    cam = r["camera"]
    w(f"{cam['width']}x{cam['height']}, lookup {r['lookup']} ({r['kernel']}), pixel filter "
      f"{r['pixel_filter']}; times by {r['clock']} (`{folder}/report.json`).")
    w("")
    w("Supersampling e(N) / t(N):")
    w("")
    curve = r.get("supersampling") or []
    gtimes = r.get("supersampling_gpu_times") or []
    w("| N | e(N) | t(N) | stamped | waited | runs |")
    w("|---|---|---|---|---|---|")
    for i, p in enumerate(curve):
        t = gtimes[i] if i < len(gtimes) else {}
        stamped = t.get("seconds") if t.get("clock") == "timestamps" else None
        w(f"| {p['spp']} | {num(p.get('rel_rmse'))} | {ms(p.get('seconds'))} | {ms(stamped)} | "
          f"{ms(t.get('wall_seconds'))} | {t.get('runs', '—')} |")
    w("")
    w("Each method: total error (debiased rel_rmse), time on the run's clock, the pass's "
      "stamped and waited medians, equivalent spp and speedup over supersampling at that "
      "error, and (hardware) the departure from the software rule:")
    w("")
    w("| method | rel_rmse | time | stamped | waited | runs | equivalent spp | speedup | rule_rel_rmse |")
    w("|---|---|---|---|---|---|---|---|---|")
    for m, v in r["methods"].items():
        g = v.get("gpu") or {}
        t = g.get("time") or {}
        stamped = t.get("seconds") if t.get("clock") == "timestamps" else None
        eq = v.get("equivalent_spp")
        eqs = "—" if eq is None else f"{eq:.0f}" + (" (extrapolated)" if v.get("equivalent_extrapolated") else "")
        sp = v.get("speedup")
        w(f"| {m} | {num(v.get('rel_rmse'))} | {ms(v.get('render_seconds'))} | {ms(stamped)} | "
          f"{ms(t.get('wall_seconds'))} | {t.get('runs', '—')} | {eqs} | "
          f"{'—' if sp is None else f'{sp:.2f}x'} | {num(g.get('rule_rel_rmse'))} |")
    # The goal: a pane at or below 256-spp supersampling's error in >= 20x less time.
    at256 = [p for p in curve if p["spp"] == 256]
    w("")
    if not at256:
        w(f"The goal (a pane at or below e(256) in at least 20x less time than t(256)): not "
          f"measured, the curve stops at N = {curve[-1]['spp'] if curve else 0}.")
    else:
        e256, t256 = at256[0]["rel_rmse"], at256[0]["seconds"]
        below = [(m, v) for m, v in r["methods"].items()
                 if v.get("rel_rmse") is not None and v["rel_rmse"] <= e256 and v.get("render_seconds")]
        if not below:
            w(f"The goal: no pane at or below e(256) = {e256:.3f}: **not reached**.")
        else:
            m, v = max(below, key=lambda mv: t256 / mv[1]["render_seconds"])
            ratio = t256 / v["render_seconds"]
            w(f"The goal: {m} at {v['rel_rmse']:.3f} <= e(256) = {e256:.3f}, in {ratio:.1f}x less "
              f"time than t(256) = {ms(t256)}: **{'reached' if ratio >= 20 else 'not reached'}**.")

with open(summary, "w") as f:
    f.write("\n".join(out) + "\n")
PY
else
    {
        echo "# The cost claim on the GPU renderer"
        echo
        echo "No python3 here to read the reports; they are:"
        echo
        tail -n +2 "$runs_tsv" | while IFS=$'\t' read -r name folder wall cmd; do
            echo "- $name: $folder/report.json ($wall s): \`$cmd\`"
        done
        [[ -z "$skipped" ]] || echo "- skipped: $skipped"
    } >"$summary"
    echo "gpu-claim: no python3: $summary lists the reports' paths only"
fi

echo
echo "gpu-claim: adapter: $adapter ($device_type)$([[ "$software" == "true" ]] && echo ' -- A SOFTWARE RASTERISER ON THE CPU: the times are CPU times')"
[[ -z "$skipped" ]] || echo "gpu-claim: skipped $skipped"
echo "gpu-claim: ${total} s; summary: $summary"
