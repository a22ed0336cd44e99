#!/usr/bin/env bash
# Lint: the clang-format check on the lines that changed since a base, and clang-tidy (the
# checked-in .clang-tidy, with build/compile_commands.json) on C++ sources.
#
#   scripts/lint.sh                  both, on the files changed since $LINT_BASE (default: main)
#   scripts/lint.sh FILE...          clang-tidy on these sources only (no format check)
#   LINT_SKIP_TIDY=1 scripts/lint.sh the format check alone (fast)
#
# A changed header is tidied through the sources that include it (HeaderFilterRegex), so name
# a source that includes it to check it alone. clang-tidy parses every OpenVDB header again
# for each file (tens of seconds a file): it runs one file at a time, or $LINT_JOBS at once.
# Exits 1 on any finding or misformatted line, 2 when it cannot run (no compile database, no
# clang-tidy, an unknown base).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
BASE=${LINT_BASE:-main}
JOBS=${LINT_JOBS:-1}
CLANG_TIDY=${CLANG_TIDY:-clang-tidy}

fail() {
    echo "lint: $*" >&2
    exit 2
}

if [ $# -gt 0 ]; then
    sources=("$@")
    check_format=0
else
    git rev-parse --verify --quiet "$BASE^{commit}" >/dev/null ||
        fail "base '$BASE' is not a commit (set LINT_BASE)"
    # Changed since the merge base, committed or not, and new files git does not ignore.
    mapfile -t changed < <({
        git diff --name-only --diff-filter=d "$(git merge-base "$BASE" HEAD)" --
        git ls-files --others --exclude-standard
    } | sort -u)
    sources=()
    for f in "${changed[@]}"; do
        case "$f" in *.cpp) sources+=("$f") ;; esac
    done
    check_format=1
fi

status=0
if [ "$check_format" = 1 ]; then
    command -v git-clang-format >/dev/null || fail "git-clang-format is not installed"
    # New files are compared whole: git clang-format only sees what git tracks.
    untracked=()
    while IFS= read -r f; do
        case "$f" in *.cpp | *.h) untracked+=("$f") ;; esac
    done < <(git ls-files --others --exclude-standard)
    diff_out=$(git clang-format --diff --extensions cpp,h "$(git merge-base "$BASE" HEAD)" -- \
        2>&1 || true)
    if [ -n "$diff_out" ] && ! grep -qE '^(no modified files to format|clang-format did not modify any files)$' <<<"$diff_out"; then
        echo "lint: lines changed since $BASE are not formatted as .clang-format says:" >&2
        echo "$diff_out" >&2
        echo "lint: fix with: git clang-format $BASE" >&2
        status=1
    fi
    for f in "${untracked[@]}"; do
        if ! clang-format --dry-run --Werror "$f" >/dev/null 2>&1; then
            echo "lint: new file $f is not formatted (clang-format -i $f)" >&2
            status=1
        fi
    done
fi

if [ "${LINT_SKIP_TIDY:-0}" != 1 ] && [ ${#sources[@]} -gt 0 ]; then
    command -v "$CLANG_TIDY" >/dev/null || fail "$CLANG_TIDY is not installed"
    [ -f "$BUILD_DIR/compile_commands.json" ] ||
        fail "no $BUILD_DIR/compile_commands.json: run scripts/build.sh first"
    # Only sources the build compiles have a command (kernels, scripts and docs have none).
    tidy=()
    for f in "${sources[@]}"; do
        [ -f "$f" ] || fail "no such file: $f"
        if grep -q "\"file\": \"[^\"]*/${f//./\\.}\"" "$BUILD_DIR/compile_commands.json"; then
            tidy+=("$f")
        else
            echo "lint: $f is not in $BUILD_DIR/compile_commands.json: not tidied" >&2
        fi
    done
    if [ ${#tidy[@]} -gt 0 ]; then
        echo "lint: clang-tidy on ${#tidy[@]} file(s), $JOBS at a time" >&2
        if ! printf '%s\0' "${tidy[@]}" |
            xargs -0 -P "$JOBS" -n 1 "$CLANG_TIDY" -p "$BUILD_DIR" --quiet; then
            echo "lint: clang-tidy found problems (above)" >&2
            status=1
        fi
    fi
fi

[ "$status" = 0 ] && echo "lint: clean" >&2
exit "$status"
