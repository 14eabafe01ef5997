#!/usr/bin/env bash
# Installs what ssdo needs on Debian 12 when it is missing, and prepares the
# environment lavapipe wants. Sourced by scripts/run and scripts/test.
set -euo pipefail

packages=(
    mesa-vulkan-drivers libvulkan-dev vulkan-validationlayers vulkan-tools   # Vulkan, lavapipe, validation
    libshaderc-dev glslang-dev spirv-tools                                   # shaderc's static libraries
    pkg-config build-essential                                               # C/C++ toolchain for -sys crates
    xvfb xdotool x11-apps imagemagick x11-utils                              # viewer tests: display, keys, screenshots
    python3                                                                  # scripts/results.py, tools/reference
)

missing=()
for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
    echo "ssdo: installing ${missing[*]}"
    sudo_cmd=()
    [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
    "${sudo_cmd[@]}" apt-get update -qq
    DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

if ! command -v cargo >/dev/null 2>&1; then
    if [ -x "$HOME/.cargo/bin/cargo" ]; then
        export PATH="$HOME/.cargo/bin:$PATH"
    else
        echo "ssdo: installing Rust with rustup (Debian 12's cargo is too old)"
        curl -sSf https://sh.rustup.rs | sh -s -- -y --profile minimal >/dev/null
        export PATH="$HOME/.cargo/bin:$PATH"
    fi
fi

if command -v rustup >/dev/null 2>&1; then
    # Cargo.toml's rust-version (meshopt 0.7 needs 1.87).
    minor=$(rustc --version | sed -E 's/^rustc 1\.([0-9]+).*/\1/')
    if [ "${minor:-0}" -lt 87 ]; then
        echo "ssdo: updating Rust (rustc $(rustc --version | cut -d' ' -f2) is older than 1.87)"
        rustup update stable >/dev/null
    fi
    cargo fmt --version >/dev/null 2>&1 || rustup component add rustfmt >/dev/null
    cargo clippy --version >/dev/null 2>&1 || rustup component add clippy >/dev/null
fi

# lavapipe prints errors unless XDG_RUNTIME_DIR is a private directory.
if [ -z "${XDG_RUNTIME_DIR:-}" ] || [ ! -d "${XDG_RUNTIME_DIR}" ] || [ ! -O "${XDG_RUNTIME_DIR}" ]; then
    export XDG_RUNTIME_DIR="${TMPDIR:-/tmp}/ssdo-xdg-$(id -u)"
fi
mkdir -p "$XDG_RUNTIME_DIR"
chmod 700 "$XDG_RUNTIME_DIR"
