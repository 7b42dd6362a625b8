#!/usr/bin/env bash
# Installs everything relief needs to build and test, from Debian 12 packages only.
# Idempotent: packages already present are skipped, so both README commands can call it.
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  libembree-dev libtbb-dev
  libtinygltf-dev nlohmann-json3-dev libstb-dev
  libopenexr-dev libturbojpeg0-dev libtinyobjloader-dev libcli11-dev
  libdraco-dev libmeshoptimizer-dev libwebp-dev  # compressed glTF: Draco meshes, meshopt buffer views, WebP images
  gltfpack webp draco  # tests/gltf_variants.cpp: quantized/meshopt (gltfpack), WebP (cwebp), Draco (draco_transcoder) test assets
  libgtest-dev libgmock-dev libbenchmark-dev
  libcpp-httplib-dev  # relief view's HTTP server
  clang-14 libclang-rt-14-dev libpng-dev ccache
  pybind11-dev python3-dev python3-pytest python3-numpy
  slurm-wlm munge  # tests/slurm/slurm_test.sh: a single-node Slurm (started by the test, not by systemd)
  chromium chromium-driver python3-selenium  # tests/browser: relief view's page in headless chromium
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "install-deps: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
