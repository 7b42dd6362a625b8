#!/usr/bin/env bash
# Installs dependencies, builds relief and renders the built-in demo scene to relief.png.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target relief
./build/relief render -o relief.png "$@"
