#!/usr/bin/env bash
# Set up the Mitsuba 3 comparison (not part of the Rust build, not run in CI).
#
#   bash scripts/compare_mitsuba/setup.sh [VENV_DIR]
#
# - installs Debian's libllvm19 (the llvm_* variants of Mitsuba JIT-compile
#   through it; scalar_* variants work without it) when apt-get is there and
#   we are root;
# - creates a Python virtual environment (default: scripts/compare_mitsuba/.venv)
#   with mitsuba, drjit and numpy;
# - prints the DRJIT_LIBLLVM_PATH to export (compare.py also finds it itself).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
venv="${1:-$here/.venv}"
mitsuba_version="${MITSUBA_VERSION:-3.9.1}"

if ! ls /usr/lib/x86_64-linux-gnu/libLLVM.so.19* /usr/lib/llvm-19/lib/libLLVM*.so* >/dev/null 2>&1; then
    if command -v apt-get >/dev/null && [ "$(id -u)" = 0 ]; then
        apt-get update -qq || true
        apt-get install -y -qq libllvm19 || echo "libllvm19 not installed: only the scalar_* variants will work" >&2
    else
        echo "libllvm19 missing and apt-get unavailable (or not root): only scalar_* variants will work" >&2
    fi
fi

python3 -m venv "$venv"
"$venv/bin/pip" install -q --upgrade pip
"$venv/bin/pip" install -q "mitsuba==$mitsuba_version" numpy

llvm="$(ls /usr/lib/x86_64-linux-gnu/libLLVM.so.19* /usr/lib/llvm-19/lib/libLLVM.so* 2>/dev/null | head -n1 || true)"
echo "venv: $venv"
"$venv/bin/python" -c "import mitsuba as mi, drjit as dr; print('mitsuba', mi.__version__, 'drjit', dr.__version__, 'variants', mi.variants())"
if [ -n "$llvm" ]; then
    echo "export DRJIT_LIBLLVM_PATH=$llvm"
fi
