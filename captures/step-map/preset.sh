#!/usr/bin/env bash
# The step map's largest |μ| under the scheme constraint-projection-hexagonal as shipped
# (assets/schemes/constraint-projection-hexagonal.toml) on the 16 × 10 cm column
# (crates/core/examples/column-16x10.toml) and hydrostatic.toml (30 × 20 cm), both at
# d0 = 1 cm after 50 steps; writes preset.csv beside this script.
#   bash captures/step-map/preset.sh     (from the repository root; about a minute)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cargo build --release -q -p sediment-mps-core --example step_map_spectrum
source "$here/spectrum-row.sh"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "scenario,scheme,settle_steps,largest_abs_mu,arg_mu,modes_above_1,surface_share" > "$here/preset.csv"
for file in crates/core/examples/column-16x10.toml assets/scenarios/hydrostatic.toml; do
  f="$tmp/$(basename "$file")"
  cat "$file" > "$f"
  printf '[stabilization]\nscheme = "constraint-projection-hexagonal"\n[ppe]\npreconditioner = "envelope-cholesky"\n' >> "$f"
  echo "$(basename "$file"),constraint-projection-hexagonal,50,$(spectrum_row "$f" 50)" | tee -a "$here/preset.csv"
done
