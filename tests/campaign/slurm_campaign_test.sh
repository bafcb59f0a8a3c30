#!/usr/bin/env bash
# slurm_campaign_test.sh BUILD_DIR SOURCE_DIR: `lauv-hil campaign submit` on a real single-node
# Slurm (tools/slurm-local: munged, slurmctld and slurmd with a generated slurm.conf in a
# temporary folder, stopped at the end): a fast campaign of four jobs as one sbatch array, its
# status followed with `campaign status` until every task has left its verdict, and the
# verdicts and measured values equal to the same campaign run by the local executor.
# Exit 77 (skipped, with the reason) where slurm-wlm or munge are missing.
set -uo pipefail
build=$(cd "$1" && pwd)
source_dir=$(cd "$2" && pwd)
source "$source_dir/tests/package/check.sh"
hil=$build/bin/lauv-hil
for program in slurmctld slurmd munged sbatch squeue jq; do
  command -v "$program" >/dev/null || { echo "SKIP: $program is missing (tools/install-deps installs slurm-wlm, munge and jq)"; exit 77; }
done
tmp=$(mktemp -d /tmp/lauv-slurm-test.XXXXXX)
chmod 755 "$tmp"
cleanup() { "$source_dir/tools/slurm-local" stop "$tmp/slurm" >/dev/null 2>&1; rm -rf "$tmp"; }
trap cleanup EXIT

cp "$source_dir/tests/campaign/data/drift.yaml" "$tmp/drift.yaml"  # the C++ CLI test's campaign too

env_line=$("$source_dir/tools/slurm-local" start "$tmp/slurm") || { echo "FAIL: tools/slurm-local start" >&2; exit 1; }
eval "$env_line"
expect_status "submit" 0 "$hil" campaign submit "$tmp/drift.yaml" --dir "$tmp/on-slurm"
expect_contains "submit says the array" "submitted to Slurm as array job" "$out"
[[ -s $tmp/on-slurm/slurm/campaign.sbatch ]] || fail "no sbatch script"
expect_contains "one task per job" "#SBATCH --array=0-3" "$(cat "$tmp/on-slurm/slurm/campaign.sbatch")"

# Followed as a user would, until every job has its verdict and no task is pending or running.
deadline=$((SECONDS + 180))
while :; do
  status=$("$hil" campaign status "$tmp/on-slurm" --json 2>&1)
  not_run=$(jq -r '.not_run' <<<"$status" 2>/dev/null || echo x)
  active=$(jq -r '.slurm.active_tasks' <<<"$status" 2>/dev/null || echo x)
  [[ $not_run == 0 && $active == 0 ]] && break
  ((SECONDS < deadline)) || { fail "the array did not finish in 180 s: $status"; break; }
  sleep 0.5
done
expect_contains "status names the array's tasks" "COMPLETED" "$(jq -r '.slurm.summary' <<<"$status")"
expect_status "report" 1 "$hil" campaign report "$tmp/on-slurm"  # two jobs fail: exit 1
expect_contains "report counts" "4 jobs: 2 pass, 2 fail, 0 invalid, 0 not run" "$out"

# The same jobs by the local executor: the same verdicts and values.
expect_status "local run" 1 "$hil" campaign run "$tmp/drift.yaml" --dir "$tmp/here" --quiet
for job in none_current0_s1 none_current0_s2 none_current1_s1 none_current1_s2; do
  slurm=$(jq -c '[.verdict, [.criteria[] | [.name, .passed, .measured]]]' "$tmp/on-slurm/jobs/$job/verdict.json")
  here=$(jq -c '[.verdict, [.criteria[] | [.name, .passed, .measured]]]' "$tmp/here/jobs/$job/verdict.json")
  expect_eq "job $job on Slurm and here" "$here" "$slurm"
done
expect_eq "report.json verdicts" "$(jq -c '[.jobs[] | [.id, .verdict]]' "$tmp/here/report.json")" \
  "$(jq -c '[.jobs[] | [.id, .verdict]]' "$tmp/on-slurm/report.json")"
"$source_dir/tools/slurm-local" stop "$tmp/slurm" >/dev/null 2>&1 || fail "tools/slurm-local stop"
left=$(pgrep -f "$tmp/slurm" || true)
expect_eq "daemons left running" "" "$left"
finish
