#!/usr/bin/env bash
# Generated code under the flight flags with gcc and clang (-O2 and -Os),
# no allocation, exception or C library symbols in its objects (memset /
# memcpy / memmove: gcc and clang turn zeroing and copy loops into calls
# unless told not to, docs/codegen.md "Flight flags"), and UBSan clean on
# random and extreme inputs.
set -euo pipefail
root=$1 gen=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
flags=(-std=c++20 -fno-exceptions -fno-rtti -Wall -Wextra -Werror -pedantic -Wconversion
       -Wsign-conversion -Wshadow -I"$gen" -I"$root")
# The compiler's own switch that keeps loops as loops.
declare -A no_libcalls=([g++]=-fno-tree-loop-distribute-patterns [clang++]=-fno-builtin)
for cxx in g++ clang++; do
  for opt in -O2 -Os; do
    dir="$work/$cxx$opt" && mkdir -p "$dir"
    for f in "$gen"/*.cpp; do
      "$cxx" "${flags[@]}" "${no_libcalls[$cxx]}" "$opt" -c "$f" -o "$dir/$(basename "$f" .cpp).o"
    done
    if nm -C "$dir"/*.o | grep -Ei ' U .*(malloc|calloc|realloc|free|operator new|operator delete|__cxa_throw|__cxa_allocate)'; then
      echo "FAIL: $cxx $opt objects reference allocation or exceptions" && exit 1
    fi
    if nm "$dir"/*.o | grep -E ' U (memset|memcpy|memmove)$'; then
      echo "FAIL: $cxx $opt objects call the C library (flight flags missing?)" && exit 1
    fi
    echo "ok: $cxx $opt"
  done
done
clang++ "${flags[@]}" -O1 -g -fsanitize=undefined -fno-sanitize-recover=all \
  "$gen"/*.cpp "$root/tests/codegen/ubsan_main.cpp" -o "$work/ubsan"
"$work/ubsan"
