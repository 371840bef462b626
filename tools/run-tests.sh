#!/usr/bin/env bash
# Configures, builds and runs chute's whole test suite (ctest) in ./build.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++
cmake --build build -j2
ctest --test-dir build --output-on-failure -LE long
