#!/usr/bin/env bash
# The closed still box (closed-box.toml) under constraint-projection-hexagonal with the
# compressibility κ = 0 and κ = 0.45e-9 1/Pa (water's, the scheme's): its rms speed and
# largest pressure at the last frame, or how it failed; writes closed-box.csv beside this
# script.   bash captures/step-map/closed-box.sh   (from the repository root; 2 minutes)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cargo build --release -q -p sediment-mps-core --example at_rest
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "compressibility_per_pa,last_frame_s,rms_speed_m_per_s,p_max_pa,outcome" > "$here/closed-box.csv"
for k in 0.0 0.45e-9; do
  sed "s/^scheme = \"constraint-projection-hexagonal\"$/scheme = \"constraint-projection-hexagonal\"\ncompressibility = $k/" "$here/closed-box.toml" > "$tmp/c.toml"
  text=$(target/release/examples/at_rest "$tmp/c.toml" 2 1 2>&1 || true)
  line=$(echo "$text" | grep -E '^t = ' | tail -1)
  t=$(echo "$line" | sed -E 's/^t = ([0-9.]+) s.*/\1/')
  rms=$(echo "$line" | sed -E 's/.*rms ([0-9.]+) m\/s,.*/\1/')
  p=$(echo "$line" | sed -E 's/.*p max ([0-9]+) Pa.*/\1/')
  if echo "$text" | grep -q 'Completed'; then
    outcome=completed
  else
    outcome="failed at t = $(echo "$text" | grep -o 'at t = [0-9.]* s: time step [0-9.e-]* s is below the minimum' | head -1 | sed 's/^at t = //')"
  fi
  echo "$k,$t,$rms,$p,${outcome:-failed}" | tee -a "$here/closed-box.csv"
done
