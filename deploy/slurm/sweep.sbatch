#!/usr/bin/env bash
# A tracksim sweep as a Slurm job array (docs/sweeps.md): array task I of N runs the cases k with
# k mod N = I; every task writes into the same results folder on the shared file system, one JSON
# per case, and skips the cases already there (resubmit the same array to finish a killed one).
#
#   sbatch --array=0-15 deploy/slurm/sweep.sbatch scenes/sweeps/paper-design.sweep.toml
#   tracksim sweep merge out/sweeps/paper-design        # once every task has ended
#
# The shard comes from SLURM_ARRAY_TASK_ID (less SLURM_ARRAY_TASK_MIN) and SLURM_ARRAY_TASK_COUNT,
# which tracksim reads itself. It is plain bash (no srun), so it also runs outside Slurm with
# those variables set: the tests run one array task that way (tests/sweep_cli.rs).
#
# Environment: TRACKSIM (the binary, default `tracksim` on PATH), SWEEP_OUT (the results folder,
# default out/sweeps/<sweep name>/ below the submission folder), SLURM_CPUS_PER_TASK (cases run at
# once in the task, default 1; each simulation then uses one solver thread).
#
#SBATCH --job-name=tracksim-sweep
#SBATCH --cpus-per-task=2
#SBATCH --mem-per-cpu=1G
#SBATCH --time=01:00:00
#SBATCH --output=sweep-%A_%a.log
set -euo pipefail

if [ $# -ne 1 ]; then
    echo "usage: sbatch --array=0-(N-1) $0 SWEEP.toml" >&2
    exit 2
fi
sweep="$1"
tracksim="${TRACKSIM:-tracksim}"
args=(sweep "$sweep" --jobs "${SLURM_CPUS_PER_TASK:-1}")
if [ -n "${SWEEP_OUT:-}" ]; then
    args+=(--out "$SWEEP_OUT")
fi
echo "array task ${SLURM_ARRAY_TASK_ID:-?} of ${SLURM_ARRAY_TASK_COUNT:-?} on $(hostname)"
exec "$tracksim" "${args[@]}"
