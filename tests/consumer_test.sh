#!/usr/bin/env bash
# Installs the built hedge into a temporary prefix and builds tests/consumer against it, as a
# downstream project would (find_package(hedge COMPONENTS core), link hedge::core only).
# Needs BUILD (hedge's build folder) and SOURCE (tests/consumer).
set -euo pipefail
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$BUILD" --prefix "$work/prefix" > "$work/install.log"
cmake -S "$SOURCE" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/configure.log" || { cat "$work/configure.log"; exit 1; }
cmake --build "$work/build" > "$work/build.log" || { cat "$work/build.log"; exit 1; }
"$work/build/consumer"
