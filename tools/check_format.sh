#!/usr/bin/env bash
# Checks that the C++ sources (src/, tests/, bench/, python/, fuzz/) are as clang-format writes them with
# the repository's .clang-format (110 columns, 4-space indent). Lists the files that differ and exits 1;
# `clang-format -i FILE` rewrites one. CLANG_FORMAT chooses the binary (default: clang-format, Debian 12's
# is version 14).
# Usage: bash tools/check_format.sh [files...]   (no files: every tracked C++ file of those folders)
set -euo pipefail
cd "$(dirname "$0")/.."
clang_format=${CLANG_FORMAT:-clang-format}
if ! command -v "$clang_format" >/dev/null; then
    echo "check_format: $clang_format not found (Debian: apt-get install clang-format)" >&2
    exit 2
fi
files=("$@")
if [ ${#files[@]} -eq 0 ]; then
    if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
        while IFS= read -r f; do files+=("$f"); done < <(git ls-files -- \
            'src/*.cpp' 'src/*.hpp' 'tests/*.cpp' 'tests/*.hpp' 'bench/*.cpp' 'bench/*.hpp' \
            'python/*.cpp' 'python/*.hpp' 'fuzz/*.cpp' 'fuzz/*.hpp')
    else
        while IFS= read -r f; do files+=("$f"); done < <(find src tests bench python fuzz -type f \
            \( -name '*.cpp' -o -name '*.hpp' \) | LC_ALL=C sort)
    fi
fi
differ=()
for f in "${files[@]}"; do
    [ -f "$f" ] || continue
    if ! "$clang_format" --dry-run -Werror --style=file "$f" >/dev/null 2>&1; then differ+=("$f"); fi
done
if [ ${#differ[@]} -gt 0 ]; then
    echo "check_format: ${#differ[@]} of ${#files[@]} files differ from clang-format's layout:" >&2
    printf '  %s\n' "${differ[@]}" >&2
    echo "fix: clang-format -i FILE... (or: bash tools/check_format.sh to list them again)" >&2
    exit 1
fi
echo "check_format: ${#files[@]} files as clang-format writes them"
