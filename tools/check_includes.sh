#!/usr/bin/env bash
# Fails when a module includes a module above it. Each rule MODULE=A,B,... names the modules that the files
# under SRC/MODULE/ may include (its own and those below it: src/CMakeLists.txt derives the rules from the
# libraries' DEPENDS and runs this before any module compiles). An include counts when it is written
# #include "X/..." with X one of the rules' modules; other includes (<...>, "file.hpp", third-party
# folders) are not the rule's business. Prints file:line for each include that breaks the rule.
#   --stamp FILE    touched when every include keeps the rule
#   --depfile FILE  a Makefile-style list of what was read (files and folders), for the build to rerun it
# Usage: bash tools/check_includes.sh [--stamp FILE] [--depfile FILE] SRC MODULE=ALLOWED,... ...
set -euo pipefail
stamp= depfile=
while [ $# -gt 0 ]; do
    case $1 in
        --stamp) stamp=$2; shift 2 ;;
        --depfile) depfile=$2; shift 2 ;;
        *) break ;;
    esac
done
if [ $# -lt 2 ]; then
    echo "usage: $0 [--stamp FILE] [--depfile FILE] SRC MODULE=ALLOWED,... ..." >&2
    exit 2
fi
root=${1%/}
shift
declare -A allowed
modules=()
for rule in "$@"; do
    modules+=("${rule%%=*}")
    allowed[${rule%%=*}]=",${rule#*=},"
done

read_paths=()
errors=0
for m in "${modules[@]}"; do
    [ -d "$root/$m" ] || continue
    while IFS= read -r d; do read_paths+=("$d"); done < <(find "$root/$m" -type d | LC_ALL=C sort)
    files=()
    while IFS= read -r f; do files+=("$f"); done < <(find "$root/$m" -type f \
        \( -name '*.hpp' -o -name '*.cpp' -o -name '*.h' -o -name '*.inl' \) | LC_ALL=C sort)
    [ ${#files[@]} -gt 0 ] || continue
    read_paths+=("${files[@]}")
    while IFS= read -r hit; do
        file=${hit%%:*}
        rest=${hit#*:}
        line=${rest%%:*}
        [[ ${rest#*:} =~ \"([A-Za-z0-9_]+)/ ]] || continue
        target=${BASH_REMATCH[1]}
        [ -n "${allowed[$target]+set}" ] || continue  # not one of the modules
        case ${allowed[$m]} in
            *",$target,"*) ;;
            *)
                echo "$file:$line: error: module '$m' includes '$target/', which is not below it" \
                     "('$m' may include ${allowed[$m]:1:-1}; dependencies: src/CMakeLists.txt)" >&2
                errors=$((errors + 1)) ;;
        esac
    done < <(grep -nHE '^[[:space:]]*#[[:space:]]*include[[:space:]]*"[A-Za-z0-9_]+/' "${files[@]}" || true)
done

if [ -n "$depfile" ]; then
    {
        printf '%s:' "${stamp// /\\ }"
        for p in "${read_paths[@]}"; do printf ' \\\n  %s' "${p// /\\ }"; done
        printf '\n'
    } > "$depfile"
fi
if [ "$errors" -gt 0 ]; then
    echo "check_includes: $errors include(s) of a module above the including one" >&2
    exit 1
fi
if [ -n "$stamp" ]; then touch "$stamp"; fi
