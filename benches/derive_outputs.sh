#!/usr/bin/env bash
# Every output of `armcheck derive` on the shipped arms, written by one binary
# into one folder, the times masked (`stats.seconds`, `regressor.seconds`,
# `base_seconds`, "… ms"): run it with the binary before and after a change
# to the symbolic code and `diff -r` the two folders, which must be
# byte-for-byte equal (stderr and the exit code are kept too).
#
#   benches/derive_outputs.sh BINARY OUT_DIR [ARM_REGEX]
#   diff -r before/ after/
#
# ARM_REGEX (grep -E on the arm names below) runs some arms only.
#
# Arms: the planar 2-link arm, the paper's arm, the PUMA 560, the UR5, the
# rotated-inertials arm, the Panda (tip panda_hand), SO-100 and SO-101
# (rotations off multiples of π/2: float coefficients under --symbols none)
# and the UR3; symbols all, none and mass; terms M,C,G,b,fk and regressor;
# JSON, text, TOML, LaTeX and Markdown.
set -uo pipefail
bin=$(realpath "$1")
out=$2
only=${3:-.}
cd "$(dirname "$0")/.."
mkdir -p "$out"
arms=(
  "planar_2link urdf/planar_2link.urdf"
  "spherical_arm urdf/spherical_arm.urdf"
  "puma560 urdf/puma560.urdf"
  "ur5 urdf/ur5.urdf"
  "rotated urdf/test_rotated_inertials.urdf"
  "panda urdf/panda.urdf --tip panda_hand"
  "so100 tests/fixtures/erd/so100.urdf"
  "so101 tests/fixtures/erd/so101.urdf"
  "ur3 tests/fixtures/erd/ur3.urdf"
)
mask() {
  sed -E -e 's/"(base_)?seconds": [-+0-9.eE]+/"\1seconds": T/' \
    -e 's/[0-9]+(\.[0-9]+)? ms\b/T ms/g'
}
for arm in "${arms[@]}"; do
  read -r name args <<<"$arm"
  grep -qE "$only" <<<"$name" || continue
  for symbols in all none mass; do
    for terms in M,C,G,b,fk regressor; do
      for format in json text toml latex markdown; do
        case $format in
          json) flag=(--json) ;;
          text) flag=() ;;
          *) flag=(--format "$format") ;;
        esac
        file="$out/$name.$symbols.$terms.$format"
        # shellcheck disable=SC2086
        "$bin" derive $args --symbols "$symbols" --terms "$terms" "${flag[@]}" \
          2>"$file.err" | mask >"$file"
        echo "exit ${PIPESTATUS[0]}" >>"$file.err"
      done
    done
  done
done
