#!/usr/bin/env bash
# One shard of a radsense run per array task (docs/scaling.md, "Slurm").
# Submit with scripts/slurm/submit.sh, which also queues the merge.
#
#   RADSENSE_SCENE, RADSENSE_SENSORS   the input files (readable on every node)
#   RADSENSE_SPP                       iterations (--spp)
#   RADSENSE_PARTS                     directory for the parts (shared)
#   RADSENSE_ARGS                      more options of `radsense run` (--seed, --estimator ...)
#   RADSENSE_BIN                       the binary (default: radsense on PATH)
#
# A task that hits its time limit gets SIGTERM: radsense finishes its unit,
# writes its checkpoint and exits with 143; requeued (--requeue, or
# resubmitted), the same task resumes from the checkpoint. A task whose
# part is complete resumes to it without work.
#SBATCH --job-name=radsense-shard
#SBATCH --cpus-per-task=8
#SBATCH --time=04:00:00
#SBATCH --requeue
#SBATCH --signal=B:TERM@120
set -euo pipefail
: "${RADSENSE_SCENE:?}" "${RADSENSE_SENSORS:?}" "${RADSENSE_SPP:?}" "${RADSENSE_PARTS:?}"
: "${SLURM_ARRAY_TASK_ID:?an array task: sbatch --array=0-(M-1)}"
bin=${RADSENSE_BIN:-radsense}
k=$SLURM_ARRAY_TASK_ID
m=${SLURM_ARRAY_TASK_COUNT:?}
part="$RADSENSE_PARTS/part-$k-of-$m.rsp"
ckpt="$RADSENSE_PARTS/part-$k-of-$m.ckpt"
resume=()
if [[ -f "$ckpt" ]]; then
  resume=(--resume "$ckpt")
fi
# shellcheck disable=SC2086 # RADSENSE_ARGS is a list of options
exec "$bin" run "$RADSENSE_SCENE" --sensors "$RADSENSE_SENSORS" --spp "$RADSENSE_SPP" \
  --shard "$k/$m" -o "$part" --checkpoint "$ckpt" --threads "${SLURM_CPUS_PER_TASK:-1}" -q \
  ${RADSENSE_ARGS:-} "${resume[@]}"
