#!/usr/bin/env bash
# A mount sweep as a Slurm job array: each array task runs one shard of the
# grid (`--shard auto` reads SLURM_ARRAY_TASK_ID, _MIN and _MAX, so an array
# 0-7 and an array 1-8 both run shards 1/8 … 8/8). merge.slurm merges them:
#
#   jid=$(sbatch --parsable docs/cluster/sweep.slurm)
#   sbatch --dependency=afterok:"$jid" docs/cluster/merge.slurm
#
# Submit from a checkout of the repository (the scenarios are read from
# there) on a file system every node sees; `cowcatcher` must be on PATH
# (`cargo install --path .`). The grid and the folders can be changed with
# the variables below, e.g. `sbatch --export=ALL,TILTS=-5:40:1 ...`.
#SBATCH --job-name=cowcatcher-sweep
#SBATCH --array=0-7
#SBATCH --cpus-per-task=2
#SBATCH --time=02:00:00
#SBATCH --output=cowcatcher-sweep-%A_%a.log
set -euo pipefail

: "${SWEEP_DIR:=sweep}"
: "${SCENARIOS:=scenarios/*.toml}"
: "${TILTS:=0:30:2}"
: "${HEIGHTS:=0.3:1.2:0.1}"

# SCENARIOS is a glob or a list, so it is left unquoted.
# shellcheck disable=SC2086
cowcatcher sweep $SCENARIOS --tilt-deg "$TILTS" --height-m "$HEIGHTS" \
    --shard auto --jobs "${SLURM_CPUS_PER_TASK:-1}" \
    --out "$SWEEP_DIR/shard-$SLURM_ARRAY_TASK_ID"
