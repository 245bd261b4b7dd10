#!/usr/bin/env bash
# One-command set-up on a fresh Debian/Ubuntu machine (or CI): the system
# libraries for offscreen rendering and Chromium (the teleop page's headless
# browser test), torch 2.14.1 first (so pip does not pick a multi-GB CUDA
# build), then this package with its test extra.
set -euo pipefail
cd "$(dirname "$0")/.."
if command -v apt-get >/dev/null 2>&1 && { ! ldconfig -p | grep -q libEGL.so.1 || ! command -v chromium >/dev/null 2>&1; }; then
    SUDO=$([ "$(id -u)" = 0 ] && echo "" || echo sudo)
    $SUDO apt-get update -qq
    $SUDO apt-get install -y -qq libegl1 libegl-mesa0 libgl1-mesa-dri libgl1 libopengl0 chromium >/dev/null
fi
python -m pip install -q "torch==2.14.1"
python -m pip install -q -e ".[test]"
