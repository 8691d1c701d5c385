#!/usr/bin/env bash
# The step map's largest |μ| of hydrostatic.toml (30 × 20 cm at d0 = 1 cm, after 50 steps)
# under constraint-projection-hexagonal; writes hydrostatic.csv beside this script.
#   bash captures/step-map/hydrostatic.sh     (from the repository root; about a minute)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cargo build --release -q -p sediment-mps-core --example step_map_spectrum
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
f="$tmp/hydrostatic.toml"
cat assets/scenarios/hydrostatic.toml > "$f"
printf '[stabilization]\nscheme = "constraint-projection-hexagonal"\n[ppe]\npreconditioner = "envelope-cholesky"\n' >> "$f"
text=$(target/release/examples/step_map_spectrum "$f" 50 2>&1)
mu=$(echo "$text" | grep -m1 -E '^  \|μ\| =' | awk '{print $3}')
arg=$(echo "$text" | grep -m1 -E '^  \|μ\| =' | awk '{print $6}')
above=$(echo "$text" | grep -E 'eigenvalues have' | awk '{print $1}')
surf=$(echo "$text" | grep -E 'weight on the' | sed -E 's/.*particles ([0-9.]+),.*/\1/')
echo "scenario,scheme,settle_steps,largest_abs_mu,arg_mu,modes_above_1,surface_share" > "$here/hydrostatic.csv"
echo "hydrostatic.toml,constraint-projection-hexagonal,50,$mu,$arg,$above,$surf" | tee -a "$here/hydrostatic.csv"
