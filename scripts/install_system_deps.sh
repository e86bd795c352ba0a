#!/usr/bin/env bash
# Debian packages for offscreen MuJoCo rendering on the CPU (Mesa EGL / OSMesa, llvmpipe)
# ffmpeg for videos, and Chromium for the replay page's browser test (tests/export/test_browser.py).
# Idempotent: does nothing when everything is present.
set -euo pipefail
packages=(libegl1 libgl1 libgles2 libosmesa6 libglx-mesa0 libegl-mesa0 libgl1-mesa-dri ffmpeg chromium)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
  SUDO=sudo
else
  SUDO=
fi
echo "installing Debian packages: ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
