#!/usr/bin/env bash
# The step map's largest |μ| for the constraint projection on the 16 × 10 cm column at rest
# (crates/core/examples/column-16x10.toml, d0 = 1 cm, Δt = 1 ms, after 50 steps) by packing,
# constraint weight and number-density radius; writes sweep.csv beside this script.
#   bash captures/step-map/sweep.sh     (from the repository root; about 3 minutes)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cargo build --release -q -p sediment-mps-core --example step_map_spectrum
source "$here/spectrum-row.sh"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
out="$here/sweep.csv"
echo "packing,constraint_weight,re_d0,settle_steps,largest_abs_mu,arg_mu,modes_above_1,surface_share" > "$out"
one() { # packing weight re settle [relaxed jitter]
  local f="$tmp/$1-$2-$3.toml"
  sed "s/^d0 = 0.01$/d0 = 0.01\nre_number_density = $3/" crates/core/examples/column-16x10.toml > "$f"
  [ "$3" = "2.1" ] || sed -i "s/^height = 0.20$/height = 0.20\nwall_layers = 6/" "$f"
  printf '[stabilization]\nscheme = "constraint-projection"\npacking = "%s"\nconstraint_weight = "%s"\n[ppe]\npreconditioner = "envelope-cholesky"\n' "$1" "$2" >> "$f"
  echo "$1,$2,$3,$4${5:+ $5 $6},$(spectrum_row "$f" "$4" "${5:-no}" "${6:-0}")" | tee -a "$out"
}
for packing in square hexagonal; do
  for weight in paper power-3 power-4 power-5 power-6 power-8 power-10; do
    one "$packing" "$weight" 2.1 50
  done
done
for re in 2.5 3.1; do
  for weight in paper power-4 power-6; do
    one hexagonal "$weight" "$re" 50
  done
done
one hexagonal power-6 2.1 1000
one hexagonal power-6 2.1 3000 relaxed 0.1
