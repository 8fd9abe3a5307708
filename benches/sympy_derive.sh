#!/bin/sh
# SymPy's two ways of deriving M, C and G against `armcheck derive`, on the
# paper's arm, the PUMA 560 and the UR5 (numeric geometry, then symbolic
# masses). Makes a venv with SymPy in $VENV (default target/sympy-venv).
# Usage: benches/sympy_derive.sh [TIMEOUT_SECONDS_OF_THE_NAIVE_WAY]
set -eu
cd "$(dirname "$0")/.."
VENV=${VENV:-target/sympy-venv}
TIMEOUT=${1:-120}
[ -x "$VENV/bin/python" ] || python3 -m venv "$VENV"
"$VENV/bin/python" -c "import sympy" 2>/dev/null || "$VENV/bin/pip" install --quiet sympy
cargo build --release --quiet
for arm in spherical_arm puma560 ur5; do
    "$VENV/bin/python" benches/sympy_derive.py "urdf/$arm.urdf" --timeout "$TIMEOUT"
    "$VENV/bin/python" benches/sympy_derive.py "urdf/$arm.urdf" --timeout "$TIMEOUT" --symbolic-masses
done
