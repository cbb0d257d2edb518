#!/usr/bin/env bash
# Strong scaling of `microdome mosaic fit` (docs/mosaic-fit.md): one simulated 2x2 mosaic, fitted
# with 1 rank x 1 thread, 2 ranks x 1 thread (mpirun) and 1 rank x 2 threads, each run REPEAT
# times from the same start (the previous run's results removed), wall time of the whole command.
# usage: scripts/bench_mosaic_fit.sh [MOSAIC_DIR] (env: MICRODOME, SIZE, LIGHTS, K, ITER, REPEAT)
set -euo pipefail
MICRODOME=${MICRODOME:-build/app/cli/microdome}
DIR=${1:-/tmp/md_bench_mosaic_fit}
SIZE=${SIZE:-128}
LIGHTS=${LIGHTS:-120}
K=${K:-3}
ITER=${ITER:-4}
REPEAT=${REPEAT:-2}
MPIRUN=(mpirun --oversubscribe)
[ "$(id -u)" = 0 ] && MPIRUN+=(--allow-run-as-root)
export OMPI_MCA_btl=self,vader OMPI_MCA_btl_vader_single_copy_mechanism=none
if [ ! -f "$DIR/mosaic.json" ]; then
  "$MICRODOME" mosaic simulate "$DIR" --fields 2 --size "$SIZE" --point-lights "$LIGHTS" --plan points >/dev/null 2>&1
fi
run() {  # label, threads per rank, launcher... (empty: none)
  local label=$1 threads=$2; shift 2
  for r in $(seq "$REPEAT"); do
    rm -rf "$DIR"/tiles/*/results/svbrdf "$DIR"/tiles/*/results/normals.exr
    local t0 t1
    t0=$(date +%s.%N)
    "$@" "$MICRODOME" mosaic fit "$DIR" --k "$K" --max-iterations "$ITER" --threads "$threads" --quiet >/dev/null 2>&1
    t1=$(date +%s.%N)
    printf "%-22s run %d: %6.2f s\n" "$label" "$r" "$(echo "$t1 - $t0" | bc)"
  done
}
echo "mosaic fit: 4 tiles of ${SIZE}x${SIZE} px, $LIGHTS point lights, K $K, $ITER iterations ($(nproc) cores)"
run "1 rank  x 1 thread" 1 env
run "2 ranks x 1 thread" 1 "${MPIRUN[@]}" -n 2
run "1 rank  x 2 threads" 2 env
