#!/usr/bin/env bash
# Installs the Debian dependencies, builds chute in ./build and runs the default job there.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++
cmake --build build -j2
cd build
OMP_NUM_THREADS="${OMP_NUM_THREADS:-2}" ./chute
