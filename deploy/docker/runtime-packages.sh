#!/usr/bin/env bash
# Prints the Debian packages that provide the shared libraries the given binaries load, one per
# line, so the runtime image installs exactly what the build linked. Debian 12 merges /lib into
# /usr/lib, and dpkg knows each library under one of the two spellings, so both are tried.
set -euo pipefail
for binary in "$@"; do ldd "$binary"; done | awk '/=> \//{print $3}' | sort -u | while read -r lib; do
  real="$(readlink -f "$lib")"
  found=""
  for path in "$lib" "$real" "/usr$lib" "/usr$real" "${lib#/usr}" "${real#/usr}"; do
    found="$(dpkg -S "$path" 2>/dev/null | head -1 | cut -d: -f1)" || true
    [ -n "$found" ] && break
  done
  [ -n "$found" ] || { echo "runtime-packages: no package provides $lib" >&2; exit 1; }
  echo "$found"
done | sort -u
