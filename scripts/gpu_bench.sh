#!/usr/bin/env bash
# One prepared run of the benchmarks on a machine with a GPU and no network: finds NVIDIA's
# OpenCL library, registers it with the ICD loader in a private vendor folder, builds
# vdbmarch, runs the kernel-path benchmark (scripts/bench_paths.py: the seven filters, direct,
# lockstep and march, on the CT head and on Marschner-Lobb 256^3 at 1920x1080, median of 5)
# and the comparison with vdb_render (scripts/bench_vs_vdb_render.sh), and writes everything to
# one folder. Without NVIDIA's library it runs on whatever OpenCL device the loader finds (PoCL
# here), which makes it a dry run of the same steps.
#
#   scripts/gpu_bench.sh [--quick] [OUT]      (OUT default: out/gpu_bench)
#
# --quick: a small frame (480x270), one repetition and the trilinear and Catmull-Rom filters
# only, to check the steps on a slow device.
#
# Budget: the whole run is meant to end within 8 minutes on one GPU. Each step runs under
# `timeout` with what is left of DEADLINE_S (default 480) seconds; a step that runs out is
# recorded as such in OUT/summary.md and the next one starts.
#
# Environment: BUILD_DIR (default build), NVIDIA_LIB_DIRS (more folders to look for
# libnvidia-opencl.so* in), DATA_DIR (the real data; default ../shared/data/real), DEADLINE_S,
# REPS (repetitions, default 5; 1 with --quick), RES (default 1920x1080; 480x270 with --quick).
# Writes: summary.md (machine, device, each step's status and time), devices.txt, build.log,
# nv_resources.md and nv_build/ (NVIDIA's own ptxas lines per filter, and trilinear's without
# its register cap), paths_ct.md, paths_ct_nocap.md (NVIDIA: trilinear without the cap),
# paths_ml256.md, vs_vdb_render/ (its results.md and images), *.log.
set -uo pipefail

quick=0
out=
for arg in "$@"; do
    case "$arg" in
        --quick) quick=1 ;;
        -h | --help)
            sed -n '2,25p' "$0"
            exit 0
            ;;
        -*)
            echo "gpu_bench: unknown option $arg" >&2
            exit 2
            ;;
        *) out=$arg ;;
    esac
done

cd "$(dirname "$0")/.."
ROOT=$(pwd)
out=${out:-out/gpu_bench}
mkdir -p "$out" || exit 1
out=$(cd "$out" && pwd)
BUILD_DIR=${BUILD_DIR:-build}
DEADLINE_S=${DEADLINE_S:-480}
if [[ $quick == 1 ]]; then
    REPS=${REPS:-1}
    RES=${RES:-480x270}
    FILTERS=trilinear,catmull-rom
else
    REPS=${REPS:-5}
    RES=${RES:-1920x1080}
    FILTERS=trilinear,catmull-rom,bspline,gradient,filtered-gradient,bilateral,ambient-occlusion
fi
start=$(date +%s)
summary=$out/summary.md

left() { echo $((DEADLINE_S - ($(date +%s) - start))); }
note() { echo "$*" | tee -a "$summary"; }

# step NAME LOG COMMAND...: runs the command under what is left of the budget and records it.
step() {
    local name=$1 log=$2
    shift 2
    local budget
    budget=$(left)
    if ((budget <= 5)); then
        note "| $name | not run: the ${DEADLINE_S} s budget is spent | |"
        return 1
    fi
    local t0 rc
    t0=$(date +%s)
    timeout --kill-after=10 "$budget" "$@" > "$log" 2>&1
    rc=$?
    local status=ok
    ((rc == 124 || rc == 137)) && status="stopped at the budget"
    ((rc != 0 && rc != 124 && rc != 137)) && status="failed (exit $rc, see $(basename "$log"))"
    note "| $name | $status | $(($(date +%s) - t0)) s |"
    return $rc
}

{
    echo "# gpu_bench $(date -u +%Y-%m-%dT%H:%M:%SZ)"
    echo
    echo "- commit: $(git rev-parse --short HEAD 2>/dev/null || echo unknown)$(git diff --quiet 2>/dev/null || echo ' (with local changes)')"
    echo "- host: $(nproc) cores, $(awk '/MemTotal/ {printf "%.0f GiB", $2 / 1048576}' /proc/meminfo), load $(cut -d' ' -f1-3 /proc/loadavg)"
    echo "- cpu: $(awk -F': ' '/model name/ {print $2; exit}' /proc/cpuinfo)"
    echo "- settings: res $RES, median of $REPS, filters $FILTERS, budget ${DEADLINE_S} s"
} > "$summary"

# NVIDIA's OpenCL library: where the driver installs it (Debian, RHEL, containers with the
# NVIDIA runtime), or wherever the dynamic linker knows it.
nvidia_lib=
for dir in ${NVIDIA_LIB_DIRS:-} /usr/lib/x86_64-linux-gnu /usr/lib64 /usr/lib /usr/local/nvidia/lib64 \
    /usr/local/nvidia/lib /usr/lib/x86_64-linux-gnu/nvidia/current /usr/lib/nvidia /run/nvidia/driver/usr/lib64; do
    for f in "$dir"/libnvidia-opencl.so.1 "$dir"/libnvidia-opencl.so.*; do
        if [[ -f $f ]]; then
            nvidia_lib=$f
            break 2
        fi
    done
done
if [[ -z $nvidia_lib ]] && command -v ldconfig > /dev/null; then
    nvidia_lib=$(ldconfig -p 2> /dev/null | awk '/libnvidia-opencl\.so/ {print $NF; exit}')
fi
if [[ -n $nvidia_lib ]]; then
    # A vendor folder of our own: the system's ICD files stay as they are, and the loader
    # (ocl-icd reads OCL_ICD_VENDORS as a folder of .icd files) sees NVIDIA's library.
    mkdir -p "$out/icd"
    echo "$nvidia_lib" > "$out/icd/nvidia.icd"
    export OCL_ICD_VENDORS=$out/icd
    note "- OpenCL: NVIDIA's library $nvidia_lib, ICD file $out/icd/nvidia.icd"
else
    note "- OpenCL: no libnvidia-opencl.so found; using the devices the ICD loader finds"
fi
if command -v nvidia-smi > /dev/null; then
    nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.max.sm --format=csv \
        > "$out/nvidia-smi.csv" 2>&1 && note "- GPU: $(tail -n +2 "$out/nvidia-smi.csv" | head -1)"
fi
echo >> "$summary"
echo "| step | status | time |" >> "$summary"
echo "|---|---|---|" >> "$summary"

# Build what the benchmarks run, not the tests (no setup: the machine has no network; the
# build needs what scripts/setup.sh installs). Release, as scripts/build.sh configures it.
build='cmake -S . -B "$0" -G Ninja -DCMAKE_BUILD_TYPE=Release ${CMAKE_ARGS:-} &&
    cmake --build "$0" -j "$(nproc)" --target vdbmarch mc_make_samples'
if ! step build "$out/build.log" bash -c "$build" "$BUILD_DIR"; then
    note "gpu_bench: the build failed; see $out/build.log"
    exit 1
fi
exe=$ROOT/$BUILD_DIR/vdbmarch
"$exe" --version > "$out/devices.txt" 2>&1
"$exe" info --devices >> "$out/devices.txt" 2>&1
# The device a render takes by default (the first GPU, else the first device).
device_line=$(grep -m1 '(gpu,' "$out/devices.txt" || grep -m1 '^  \[' "$out/devices.txt")
note "| device | ${device_line:-none found} | |"
[[ -n $device_line ]] || exit 1
device=$(echo "$device_line" | sed -n 's/^ *\[\([0-9]*\)\].*/\1/p')

# NVIDIA's own compiler: registers, stack and spills per kernel of each filter's program, as
# its ptxas reports them (-cl-nv-verbose, cl_nv_compiler_options), beside the figures of
# scripts/gpu_resources.sh (clang and libclc, no GPU). One tiny frame a filter, no program
# cache, each build log kept (VDBMARCH_BUILD_LOG).
nvidia=0
if grep -q 'cl_nv_compiler_options' "$out/devices.txt" || [[ $device_line == *NVIDIA* ]]; then
    nvidia=1
fi
if [[ $nvidia == 1 ]]; then
    mkdir -p "$out/nv_build"
    # shellcheck disable=SC2016 # expanded by the inner shell, from its arguments
    # One build: NAME FILTER [VAR=VALUE...], its log in nv_build/NAME.log.
    nv='build() {
            local name=$1 filter=$2
            shift 2
            env "$@" VDBMARCH_EXTRA_BUILD_OPTIONS=-cl-nv-verbose VDBMARCH_BUILD_LOG="$dir/$name.log" \
                VDBMARCH_TUNED_PATHS="" "$exe" render --filter "$filter" --res 16x16 -q \
                --no-program-cache --device "$device" -o "$dir/$name.exr" || exit 1
            grep -E "ptxas info|bytes stack frame|Used [0-9]+ registers" "$dir/$name.log" ||
                echo "(no ptxas lines in the build log)"
        }
        filters=$1 dir=$2 exe=$3 device=$4
        for f in ${filters//,/ }; do
            echo "## $f"
            build "$f" "$f"
        done
        echo "## trilinear without its register cap (VDBMARCH_REGISTER_CAP=0)"
        build trilinear_nocap trilinear VDBMARCH_REGISTER_CAP=0'
    step "NVIDIA ptxas resources" "$out/nv_resources.md" bash -c "$nv" nv "$FILTERS" \
        "$out/nv_build" "$exe" "$device"
else
    note "| NVIDIA ptxas resources | not run: not an NVIDIA device | |"
fi

data=${DATA_DIR:-$ROOT/../shared/data/real}
if [[ ! -d $data ]]; then
    common=$(git rev-parse --path-format=absolute --git-common-dir 2> /dev/null || true)
    [[ -n $common ]] && data=$(dirname "$common")/../shared/data/real
fi
ct=$data/ct_head_invesalius_cranium.vdb
ml=$ROOT/out/big/marschner_lobb_256.vdb
[[ -f $ml ]] || step "make ML 256^3" "$out/make_ml.log" "$ROOT/$BUILD_DIR/samples/mc_make_samples" \
    "$ROOT/out/big" --ml 256

# The kernel paths. Stored tuned paths must not pick anything here; the program cache is
# used after the first run of each program (the benchmark times kernels, not builds).
export VDBMARCH=$exe VDBMARCH_TUNED_PATHS=
if [[ -f $ct ]]; then
    step "paths: CT head $RES" "$out/paths_ct.md" scripts/bench_paths.py --grid "$ct" --res "$RES" \
        --filters "$FILTERS" --repeat "$REPS" --device "$device" -- --translate 0,0,420 \
        --lookat 0,0,0 --density-scale 0.02
    # Trilinear is built with a register cap on NVIDIA's compiler (FilterConfig::gpuRegisterCap),
    # chosen from clang's code without a GPU: the same paths without it, to compare with its
    # row above.
    if [[ $nvidia == 1 ]]; then
        step "paths: CT head $RES, trilinear without its register cap" "$out/paths_ct_nocap.md" \
            env VDBMARCH_REGISTER_CAP=0 scripts/bench_paths.py --grid "$ct" --res "$RES" \
            --filters trilinear --repeat "$REPS" --device "$device" -- --translate 0,0,420 \
            --lookat 0,0,0 --density-scale 0.02
    fi
else
    note "| paths: CT head | not run: $ct missing | |"
fi
if [[ -f $ml ]]; then
    step "paths: ML 256^3 $RES" "$out/paths_ml256.md" scripts/bench_paths.py --grid "$ml" \
        --res "$RES" --filters "$FILTERS" --repeat "$REPS" --device "$device"
fi

# vdb_render against vdbmarch (CPU against the device): the frames at RES only; its own
# kernel-path section is left out, bench_paths.py above covers the paths.
if command -v vdb_render > /dev/null; then
    step "vs vdb_render $RES" "$out/vs_vdb_render.log" env OUT_DIR="$out/vs_vdb_render" \
        SIZES="$RES" REPS="$REPS" CONTROLS=0 PATHS=0 DATA_DIR="$data" scripts/bench_vs_vdb_render.sh
else
    note "| vs vdb_render | not run: vdb_render not found (Debian libopenvdb-tools) | |"
fi
note ""
note "total $(($(date +%s) - start)) s; results in $out"
