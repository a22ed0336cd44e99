#!/usr/bin/env bash
# The GPU resources of every kernel of every program a GPU builds, measured without a GPU:
# each program variant of device/kernels/variants.txt that a GPU builds (the MC_ROW_COPIES=0
# lines: device::defaultMarchCopies gives the elements layout where local memory is on chip,
# and device::marchRaysPerItem 1 ray a march work-item) is compiled to PTX by Debian's clang
# with libclc's NVIDIA OpenCL library, then assembled by the CUDA toolkit's ptxas, whose -v
# report gives each kernel's registers, stack frame, spills and static shared memory. Writes a
# Markdown table to stdout and to OUT.
#
#   scripts/gpu_resources.sh [-j JOBS] OUT
#
# Environment: VARIANTS (another variant list, e.g. a few of its lines), CLANG (default
# clang-15: libclc-15's bitcode is LLVM 15's, which older clangs cannot read), LIBCLC (libclc's
# nvptx64--nvidiacl.bc), PTXAS (default the CUDA toolkit's), PTX_ARCH (the target clang
# generates for, default sm_80), ARCH (the GPU ptxas assembles for, default sm_90, an H100),
# CAPS (0: assemble without the register caps the renderer gives NVIDIA's compiler).
# Needs no GPU and no OpenCL device; scripts/setup.sh installs clang-15 and libclc-15, the CUDA
# toolkit is NVIDIA's.
set -euo pipefail

usage() {
    echo "usage: $0 [-j JOBS] OUT" >&2
    exit 2
}

jobs=$(nproc 2>/dev/null || echo 2)
while getopts "j:h" opt; do
    case "$opt" in
        j) jobs=$OPTARG ;;
        *) usage ;;
    esac
done
shift $((OPTIND - 1))
[ $# -eq 1 ] || usage
out=$1

root=$(cd "$(dirname "$0")/.." && pwd)
source_cl=$root/device/kernels/raycast.cl
variants=${VARIANTS:-$root/device/kernels/variants.txt}
CLANG=${CLANG:-clang-15}
LIBCLC=${LIBCLC:-/usr/lib/clc/nvptx64--nvidiacl.bc}
if [ -z "${PTXAS:-}" ]; then
    if command -v ptxas >/dev/null 2>&1; then
        PTXAS=$(command -v ptxas)
    else
        PTXAS=/usr/local/cuda/bin/ptxas
    fi
fi
PTX_ARCH=${PTX_ARCH:-sm_80}
ARCH=${ARCH:-sm_90}

die() {
    echo "gpu_resources: $*" >&2
    exit 1
}
command -v "$CLANG" >/dev/null 2>&1 ||
    die "'$CLANG' not found (Debian package clang-15; scripts/setup.sh)"
[ -r "$LIBCLC" ] || die "'$LIBCLC' not found (Debian package libclc-15; scripts/setup.sh)"
[ -x "$PTXAS" ] || command -v "$PTXAS" >/dev/null 2>&1 ||
    die "ptxas not found at '$PTXAS' (NVIDIA's CUDA toolkit; set PTXAS)"

# The GPU lines of the variant list, in its order.
mapfile -t lines < <(grep -v '^[[:space:]]*\(#\|$\)' "$variants" | grep -- '-D MC_ROW_COPIES=0')
[ ${#lines[@]} -gt 0 ] || die "no MC_ROW_COPIES=0 line in $variants"

# A short name of a variant: its value filter, then what it adds, then the rays a march
# work-item marches (rN).
label() {
    local opts=$1 v g a r name
    v=$(sed -n 's/.*MC_VALUE_FILTER=\([0-9]*\).*/\1/p' <<<"$opts")
    g=$(sed -n 's/.*MC_GRADIENT=\([0-9]*\).*/\1/p' <<<"$opts")
    a=$(sed -n 's/.*MC_AO_RADIUS=\([0-9]*\).*/\1/p' <<<"$opts")
    r=$(sed -n 's/.*MC_MARCH_RAYS=\([0-9]*\).*/\1/p' <<<"$opts")
    case "$v" in
        0) name=trilinear ;;
        1) name=catmull-rom ;;
        2) name=bspline ;;
        3) name=bilateral ;;
        4) name=mitchell-netravali ;;
        *) name="value $v" ;;
    esac
    case "$g" in
        0) ;;
        1) name="$name +gradient" ;;
        2) name="$name +filtered-gradient" ;;
        *) name="$name +gradient $g" ;;
    esac
    [ "${a:-0}" = 0 ] || name="$name +ao$a"
    echo "$name r$r"
}

# The register cap the renderer gives NVIDIA's compiler for a variant (-cl-nv-maxrregcount,
# FilterConfig::gpuRegisterCap), as ptxas's option: 96 for trilinear alone (its plane-sums
# program), nothing for the others.
register_cap() {
    case "$1" in
        *"MC_VALUE_FILTER=0 "*"MC_PLANE_SUMS=1"*) echo "-maxrregcount=96" ;;
    esac
}

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# Compiles and assembles variant $1 (an index into lines); leaves $tmp/$1.rows, one line a
# kernel: name, registers, stack frame, spill stores, spill loads, shared memory (bytes).
measure() {
    local i=$1
    local -a opts
    read -r -a opts <<<"${lines[$i]}"
    # libclc spells its target nvptx64-unknown-nvidiacl; clang's is nvptx64-nvidia-nvcl, the
    # same data layout, so the linker's warning that the triples differ says nothing.
    "$CLANG" -x cl -cl-std=CL1.2 -target nvptx64-nvidia-nvcl -march="$PTX_ARCH" -S \
        -Xclang -mlink-builtin-bitcode -Xclang "$LIBCLC" -Wno-linker-warnings \
        "${opts[@]}" -I "$root" "$source_cl" -o "$tmp/$i.ptx" 2>"$tmp/$i.log" || return 1
    local -a cap=()
    [ "${CAPS:-1}" = 0 ] || read -r -a cap <<<"$(register_cap "${lines[$i]}")"
    "$PTXAS" -arch="$ARCH" -v "${cap[@]}" "$tmp/$i.ptx" -o "$tmp/$i.cubin" 2>>"$tmp/$i.log" ||
        return 1
    awk '
        /Compiling entry function/ { k = $0; sub(/.*function .\047?/, "", k); sub(/\047.*/, "", k);
                                     kernel = k; order[++n] = k }
        /bytes stack frame/ { stack[kernel] = $1; st[kernel] = $5; ld[kernel] = $9 }
        /Used [0-9]+ registers/ {
            for (f = 1; f <= NF; ++f) if ($f == "Used") regs[kernel] = $(f + 1)
            smem[kernel] = 0
            if (match($0, /[0-9]+ bytes smem/)) smem[kernel] = substr($0, RSTART, RLENGTH) + 0
        }
        END { for (j = 1; j <= n; ++j) { k = order[j]
                  printf "%s\t%s\t%s\t%s\t%s\t%s\n", k, regs[k], stack[k], st[k], ld[k], smem[k] } }
    ' "$tmp/$i.log" >"$tmp/$i.unordered"
    # The kernels in the program's order (ptxas reports them last to first).
    grep -o '^\.entry [A-Za-z0-9_]*' "$tmp/$i.ptx" | cut -d' ' -f2 | while read -r k; do
        grep -P "^$k\t" "$tmp/$i.unordered" || true
    done >"$tmp/$i.rows"
    [ -s "$tmp/$i.rows" ]
}

echo "gpu_resources: ${#lines[@]} program variants, $jobs at a time" >&2
running=0
for i in "${!lines[@]}"; do
    (measure "$i" && touch "$tmp/$i.ok") &
    running=$((running + 1))
    if [ "$running" -ge "$jobs" ]; then
        wait -n || true
        running=$((running - 1))
    fi
done
wait

failed=0
for i in "${!lines[@]}"; do
    if [ ! -e "$tmp/$i.ok" ]; then
        echo "gpu_resources: variant '${lines[$i]}' failed:" >&2
        cat "$tmp/$i.log" >&2 || true
        failed=1
    fi
done
[ "$failed" = 0 ] || exit 1

clang_version=$("$CLANG" --version | head -n 1)
libclc_version=$(dpkg-query -W -f='${Package} ${Version}' libclc-15 2>/dev/null ||
    echo "libclc at $LIBCLC")
ptxas_version=$("$PTXAS" --version | grep -m 1 release || "$PTXAS" --version | tail -n 1)
{
    echo "Program variants of ${variants#"$root"/} a GPU builds (MC_ROW_COPIES=0), compiled"
    echo "by $clang_version for $PTX_ARCH with $libclc_version and assembled by ptxas"
    echo "($ptxas_version) for $ARCH. rN: rays a march work-item marches (MC_MARCH_RAYS)."
    if [ "${CAPS:-1}" = 0 ]; then
        echo "No register caps."
    else
        echo "capN: assembled with -maxrregcount=N, the renderer's -cl-nv-maxrregcount."
    fi
    echo "Shared memory: the static \`__local\` variables; the march ring is a kernel argument,"
    echo "sized at launch, which ptxas does not see."
    echo
    printf '| %s | %s | %s | %s | %s | %s |\n' "program variant" kernel registers \
        "stack frame (bytes)" "spill stores / loads (bytes)" "shared memory (bytes)"
    echo "|---|---|---|---|---|---|"
    for i in "${!lines[@]}"; do
        name=$(label "${lines[$i]}")
        [ "${CAPS:-1}" = 0 ] || name="$name$(register_cap "${lines[$i]}" | sed 's/-maxrregcount=/ cap/')"
        while IFS=$'\t' read -r k regs stack st ld smem; do
            echo "| $name | $k | $regs | $stack | $st / $ld | $smem |"
        done <"$tmp/$i.rows"
    done
} | tee "$out"
