#!/usr/bin/env bash
# The deep still column (deep-column.toml) at fixed steps Δt: its rms speed at 0.3 s, and
# Δt √(g H)/d0 with √(g H) = √(p/ρ) at its bed (H = 0.4 m); writes deep-column.csv beside this script.
#   bash captures/step-map/deep-column.sh     (from the repository root; about 2 minutes)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cargo build --release -q -p sediment-mps-core --example at_rest
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "max_dt_s,rms_speed_at_0.3s_m_per_s,p_max_at_0.3s_pa,dt_sqrt_gh_over_d0" > "$here/deep-column.csv"
for dt in 0.0005 0.0007 0.0008 0.0009 0.001; do
  sed "s/^end = 0.3$/end = 0.3\nmax_dt = $dt/" "$here/deep-column.toml" > "$tmp/c.toml"
  line=$(target/release/examples/at_rest "$tmp/c.toml" 2 1 2>&1 | grep -E '^t = 0\.3' | tail -1)
  rms=$(echo "$line" | sed -E 's/.*rms ([0-9.]+) m\/s,.*/\1/')
  p=$(echo "$line" | sed -E 's/.*p max ([0-9]+) Pa.*/\1/')
  ratio=$(python3 -c "print(f'{$dt * (9.81 * 0.4) ** 0.5 / 0.005:.3f}')")
  echo "$dt,$rms,$p,$ratio" | tee -a "$here/deep-column.csv"
done
