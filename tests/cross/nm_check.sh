#!/bin/sh
# The flight code's objects may call nothing from the C library and allocate
# nothing: no memset / memcpy / memmove (the flight flags keep loops as
# loops, docs/codegen.md "Flight flags"), malloc / free, new / delete or
# exception support. Usage: nm_check.sh NM OBJECT...
nm=$1
shift
if "$nm" "$@" | grep -E ' U (memset|memcpy|memmove|malloc|calloc|realloc|free|_Znw|_Zna|_Zdl|_Zda|__cxa_)'; then
  echo "FAIL: the flight code calls the C library or allocates (above)"
  exit 1
fi
echo "ok: the flight code calls nothing from the C library"
