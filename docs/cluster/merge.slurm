#!/usr/bin/env bash
# Merges the shards that sweep.slurm's array wrote into the whole sweep's
# CSV, heatmaps and summary (byte for byte what one machine would write).
# Submit it after the array: sbatch --dependency=afterok:JOBID merge.slurm
#SBATCH --job-name=cowcatcher-merge
#SBATCH --time=00:15:00
#SBATCH --output=cowcatcher-merge-%j.log
set -euo pipefail

: "${SWEEP_DIR:=sweep}"

cowcatcher sweep merge "$SWEEP_DIR"/shard-* --out "$SWEEP_DIR/whole"
