#!/bin/bash
# Back-to-back timing: ours (default time-step rule) and the peers, same dam break.
set -u
S=/work/peers-scratch; P=/work/shared/peers; BIN=/work/main/target/release/sediment-mps
OUT=$S/timing; mkdir -p $OUT
ours() { # dp-label refine until
  local d=$OUT/ours-$1-$4; rm -rf $d
  local t0=$(date +%s.%N)
  $BIN run /work/main/assets/scenarios/dam-break-benchmark.toml --refine $2 --until $3 --threads 2 --quiet --out $d 2>$d.err
  local t1=$(date +%s.%N)
  local steps=$(python3 -c "import json;print(json.load(open('$d/summary.json'))['steps'])")
  local np=$(python3 -c "import json;c=json.load(open('$d/summary.json'))['particles'];print(c['liquid']+c['solid']+c['wall'])")
  local wall=$(python3 -c "import json;print(json.load(open('$d/summary.json'))['wall_seconds'])")
  echo "code=sediment-mps dp=$1 tmax=$3 particles=$np steps=$steps wall_s=$wall process_s=$(echo "$t1 - $t0" | bc) us_per_particle_step=$(python3 -c "print(1e6*$wall/($np*$steps))")"
}
for rep in 1 2 3; do
  ours 0.00625 1 0.5 $rep
  $P/run.sh $S dsph-verlet 0.00625 0.5
  ours 0.003125 2 0.1 $rep
  $P/run.sh $S dsph-verlet 0.003125 0.1
done
$P/run.sh $S polymps 0.00625 0.5
$P/run.sh $S polymps 0.003125 0.1
