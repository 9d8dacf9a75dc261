#!/usr/bin/env bash
# The merge of a sharded radsense run, queued by scripts/slurm/submit.sh
# after every array task has ended well (--dependency=afterok).
#   RADSENSE_PARTS, RADSENSE_SHARDS, RADSENSE_OUTPUT, RADSENSE_BIN
#SBATCH --job-name=radsense-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
set -euo pipefail
: "${RADSENSE_PARTS:?}" "${RADSENSE_SHARDS:?}" "${RADSENSE_OUTPUT:?}"
bin=${RADSENSE_BIN:-radsense}
m=$RADSENSE_SHARDS
parts=()
for ((k = 0; k < m; k++)); do
  parts+=("$RADSENSE_PARTS/part-$k-of-$m.rsp")
done
exec "$bin" merge "${parts[@]}" -o "$RADSENSE_OUTPUT" -q
