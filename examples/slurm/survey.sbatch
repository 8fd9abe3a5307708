#!/bin/bash
# A survey of a corpus of robot descriptions as a Slurm job array: task K of
# N surveys shard K/N (every N-th description of the sorted corpus from the
# K-th) into its own rows file; when all are done, merge them:
#
#   jobid=$(sbatch --parsable --array=1-8 examples/slurm/survey.sbatch CORPUS OUT)
#   sbatch --dependency=afterok:$jobid --wrap "armcheck survey merge OUT/*.jsonl -o survey.md"
#
# A task that is killed (time limit, preemption) and requeued resumes: the
# rows it wrote are kept (--resume) and only the missing descriptions run.
# Arrays numbered from 0 (--array=0-7) work too: K counts from the first task.
#
# Environment: ARMCHECK (the binary; default `armcheck` on PATH),
# PACKAGE_PATH (where package:// meshes are found), BUDGET (seconds per
# description; default armcheck's).
#SBATCH --job-name=armcheck-survey
#SBATCH --cpus-per-task=2
#SBATCH --mem-per-cpu=4G
#SBATCH --time=01:00:00
#SBATCH --output=armcheck-survey-%A_%a.log
set -euo pipefail

corpus=${1:?usage: sbatch --array=1-N survey.sbatch CORPUS [OUT]}
out=${2:-survey-rows}
armcheck=${ARMCHECK:-armcheck}
n=${SLURM_ARRAY_TASK_COUNT:?run as a job array: sbatch --array=1-N}
k=$((SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-1} + 1))

args=(survey "$corpus" --shard "$k/$n" --jobs "${SLURM_CPUS_PER_TASK:-1}" --resume
      -o "$out/shard-$k-of-$n.jsonl")
if [[ -n ${PACKAGE_PATH:-} ]]; then args+=(--package-path "$PACKAGE_PATH"); fi
if [[ -n ${BUDGET:-} ]]; then args+=(--budget "$BUDGET"); fi

mkdir -p "$out"
exec "$armcheck" "${args[@]}"
