#!/usr/bin/env bash
# A radsense run as a Slurm job array of M shards, then the merge as a
# dependent job (docs/scaling.md, "Slurm"):
#
#   scripts/slurm/submit.sh SCENE SENSORS SPP M PARTS_DIR OUT.json [run options...]
#
# sbatch options (partition, account, time) go in SBATCH_* variables or
# the scripts' #SBATCH lines. Prints the two job ids.
set -euo pipefail
if (($# < 6)); then
  sed -n '2,9p' "$0" >&2
  exit 2
fi
here=$(cd "$(dirname "$0")" && pwd)
scene=$1 sensors=$2 spp=$3 m=$4 parts=$5 out=$6
shift 6
mkdir -p "$parts"
export RADSENSE_SCENE=$scene RADSENSE_SENSORS=$sensors RADSENSE_SPP=$spp RADSENSE_PARTS=$parts
export RADSENSE_ARGS="$*" RADSENSE_SHARDS=$m RADSENSE_OUTPUT=$out
array=$(sbatch --parsable --export=ALL --array="0-$((m - 1))" "$here/radsense-shard.sbatch")
array=${array%%;*}
merge=$(sbatch --parsable --export=ALL --dependency="afterok:$array" "$here/radsense-merge.sbatch")
echo "shards: job $array (array 0-$((m - 1))), merge: job ${merge%%;*}"
