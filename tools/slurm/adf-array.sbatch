#!/usr/bin/env bash
# One task of a Slurm job array over a scene list: task k of N runs
#   adf batch LIST --out ROOT --shard k/N [adf batch options]
# so the tasks split the list (scene i belongs to task i mod N) without talking to each other.
# A task that is requeued or resubmitted skips the scenes already complete (ROOT/<name>/DONE).
# Submit it with tools/slurm/submit, which computes N; by hand:
#   sbatch --array=0-$((N-1)) tools/slurm/adf-array.sbatch LIST ROOT --minutes 3 --pairs 200
# The adf binary: $ADF when set (sbatch exports the submitting environment), else adf on PATH.
# The resource lines are for one default scene (3 min training, 200 pairs at 400x300; see
# docs/scale.md); command-line sbatch options override them.
#SBATCH --job-name=adf-batch
#SBATCH --cpus-per-task=8
#SBATCH --mem=8G
#SBATCH --time=04:00:00
#SBATCH --output=adf-batch-%A_%a.log
#SBATCH --requeue
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: sbatch --array=0-(N-1) adf-array.sbatch LIST ROOT [adf batch options]" >&2
  exit 2
fi
list="$1"
root="$2"
shift 2
: "${SLURM_ARRAY_TASK_ID:?not running as a task of a job array (sbatch --array=0-(N-1))}"
: "${SLURM_ARRAY_TASK_COUNT:?not running as a task of a job array (sbatch --array=0-(N-1))}"
echo "adf-array: task ${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT} of job ${SLURM_ARRAY_JOB_ID:-?} on $(hostname)," \
  "${SLURM_CPUS_PER_TASK:-?} CPUs" >&2
exec "${ADF:-adf}" batch "$list" --out "$root" --shard "${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}" "$@"
