#!/usr/bin/env bash
# The README's table of µs per particle-step: one `profile` per case, on 2 threads, each
# report as JSON in captures/performance/profile/ (`sediment-mps tables` writes the table
# from them). Run from the repository root on an otherwise idle machine, after
# `cargo build --release`: bash captures/performance/profile_table.sh [BIN]
set -euo pipefail
bin=${1:-target/release/sediment-mps}
out=captures/performance/profile
mkdir -p "$out"
p() { local name=$1; shift; echo "== $name: profile $*" >&2; "$bin" profile "$@" --threads 2 --json "$out/$name.json" >/dev/null; }
p paper gotoh-fredsoe-2000 --steps 100
p paper-refine-2 gotoh-fredsoe-2000 --refine 2 --steps 40
p paper-refine-4 gotoh-fredsoe-2000 --refine 4 --steps 15
p dam-break dam-break-benchmark --steps 50
p dam-break-refine-2 dam-break-benchmark --refine 2 --from 0.2 --steps 60
p still-tank assets/scenarios/still-tank-1m.toml --steps 3
date -u +"%Y-%m-%d" > "$out/date.txt"
nproc > "$out/cores.txt"
