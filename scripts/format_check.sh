#!/usr/bin/env bash
# The clang-format check of the whole tree: every tracked C++ source and header formatted as
# .clang-format says (Debian's clang-format, installed by scripts/setup.sh). The tree was
# formatted once, so the check covers every file, not only the changed lines
# (scripts/lint.sh checks those, with clang-tidy). The OpenCL program's .cl files are not
# formatted: their layout follows the kernels' stages, not a C++ style.
# Exits 1 naming each misformatted file, 2 when clang-format is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
CLANG_FORMAT=${CLANG_FORMAT:-clang-format}
command -v "$CLANG_FORMAT" >/dev/null || {
    echo "format_check: $CLANG_FORMAT is not installed (scripts/setup.sh installs it)" >&2
    exit 2
}
bad=()
while IFS= read -r f; do
    "$CLANG_FORMAT" --dry-run --Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done < <(git ls-files '*.cpp' '*.h')
if [ ${#bad[@]} -gt 0 ]; then
    echo "format_check: ${#bad[@]} file(s) not formatted as .clang-format says:" >&2
    printf '  %s\n' "${bad[@]}" >&2
    echo "format_check: fix with: $CLANG_FORMAT -i ${bad[*]}" >&2
    exit 1
fi
echo "format_check: $(git ls-files '*.cpp' '*.h' | wc -l) files formatted"
