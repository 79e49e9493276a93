#!/usr/bin/env bash
# Installs the system packages tilelight needs to build and run, when they are missing:
# the Vulkan loader, Mesa's lavapipe (Vulkan on the CPU), the Khronos validation layers,
# and glslc, the GLSL compiler build.rs runs (shaderc, as Debian and Ubuntu package it).
# Debian/Ubuntu only; does nothing when everything is already present.
# With TILELIGHT_SHADERC_SOURCE=1 it installs the tools of shaderc's source build instead
# of glslc (cmake, ninja, g++, python3, git), for `cargo build --features shaderc`.
set -euo pipefail

packages=(
    libvulkan1              # the Vulkan loader
    mesa-vulkan-drivers     # lavapipe, plus Mesa's GPU drivers
    vulkan-validationlayers # VK_LAYER_KHRONOS_validation, used by the tests
)
if [ "${TILELIGHT_SHADERC_SOURCE:-0}" = 1 ]; then
    packages+=(cmake ninja-build g++ python3 git) # shaderc's source build
else
    packages+=(glslc) # build.rs compiles the shaders with it
fi

missing=()
for p in "${packages[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
        missing+=("$p")
    fi
done

if [ ${#missing[@]} -eq 0 ]; then
    exit 0
fi

echo "tilelight setup: installing ${missing[*]}" >&2
sudo=""
if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null 2>&1; then
        sudo="sudo"
    else
        echo "tilelight setup: need root (or sudo) to install: ${missing[*]}" >&2
        exit 1
    fi
fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
# A release without a glslc package gets the tools of shaderc's source build instead;
# scripts/tilelight and scripts/test then build with `--features shaderc`.
if [[ " ${missing[*]} " == *" glslc "* ]] && ! apt-cache show glslc >/dev/null 2>&1; then
    echo "tilelight setup: this release has no glslc package; installing shaderc's source-build tools" >&2
    missing=("${missing[@]/glslc/}")
    missing+=(cmake ninja-build g++ python3 git)
fi
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
