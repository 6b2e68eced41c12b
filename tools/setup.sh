#!/usr/bin/env bash
# Installs the project's build and test dependencies from Debian bookworm packages when missing.
# Idempotent: does nothing when every package is already installed.
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config
  libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers vulkan-tools glslang-tools
  libglfw3-dev libglm-dev libtinygltf-dev libopenimageio-dev openimageio-tools
  libpng-dev libgtest-dev nlohmann-json3-dev libcli11-dev libeigen3-dev libtbb-dev libembree-dev
  libimgui-dev xvfb xauth python3 python3-matplotlib python3-numpy
  clang-14 libclang-rt-14-dev   # tools/test.sh --sanitize, tools/fuzz.sh (ASan, UBSan, libFuzzer)
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $sudo_cmd apt-get update -qq
  $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
