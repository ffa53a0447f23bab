#!/usr/bin/env bash
# The cluster test (ctest label `cluster`, issue 19): a one-node Slurm from
# Debian's packages, a campaign of 8 generated cells in 4 shards through
# scripts/campaign, its report against the same campaign run with --jobs 2,
# then a second campaign with one shard cancelled: the merged report names
# the missing runs and `scripts/campaign --resume` completes it. Every
# daemon it started is stopped, and checked gone.
# Usage: campaign_test.sh SOURCE_DIR WORK_DIR
set -euo pipefail
src="$1" work="$2"
node="$work/slurm"
fail() { echo "FAIL: $*" >&2; exit 1; }

cleanup() {
  local rc=$? pids="" f t
  export SLURM_CONF="$node/slurm.conf"
  if [[ -f "$node/slurmctld.pid" ]]; then
    scancel --user "$(id -un)" 2>/dev/null || true
    for t in $(seq 30); do squeue -h 2>/dev/null | grep -q . || break; sleep 1; done
  fi
  for f in slurmd slurmctld munged; do [[ -f "$node/$f.pid" ]] && pids+=" $(cat "$node/$f.pid")"; done
  "$src/tests/cluster/slurm_node.sh" stop "$node" || true
  # None of the daemons it started may be left (a system Slurm is not ours).
  for p in $pids; do
    if kill -0 "$p" 2>/dev/null; then echo "FAIL: daemon $p still running after the test" >&2; rc=1; fi
  done
  exit $rc
}
rm -rf "$work"
mkdir -p "$work"
trap cleanup EXIT
"$src/tests/cluster/slurm_node.sh" start "$node"
export SLURM_CONF="$node/slurm.conf"

# Waits until a job has left the queue (at most $2 seconds).
wait_job() {
  local job="$1" limit="${2:-240}" t=0
  while squeue -h -j "$job" 2>/dev/null | grep -q .; do
    sleep 1
    t=$((t + 1))
    ((t < limit)) || fail "job $job still queued after $limit s"
  done
}
# The parts of two reports' summary.json that must be equal (campaign_test.cmake's).
same_report() {
  cmake -DA="$1" -DB="$2" -P "$src/tests/cluster/same_report.cmake" || fail "the reports $1 and $2 differ"
}

# 0. Without Slurm: one line, the one-machine command, exit 1.
set +e
nos=$(CAPSTAN_SBATCH=/nonexistent/sbatch "$src/scripts/campaign" --generate fixture:8 --shards 4 --out "$work/none" 2>&1)
rc=$?
set -e
[[ $rc -eq 1 && $(echo "$nos" | wc -l) -eq 1 && "$nos" == *"no Slurm here"*"eval --scenario"*"--jobs"* ]] ||
  fail "without Slurm scripts/campaign said (exit $rc): $nos"
[[ ! -e "$work/none" ]] || fail "without Slurm scripts/campaign still wrote $work/none"

# 1. 8 generated cells, 4 shards, on the cluster.
t0=$(date +%s.%N)
"$src/scripts/campaign" --generate fixture:8 --shards 4 --out "$work/c1" | tee "$work/c1.txt"
grep -q "array job" "$work/c1.txt" || fail "scripts/campaign printed no job ids"
wait_job "$(cat "$work/c1/merge_job")"
t1=$(date +%s.%N)
[[ -f "$work/c1/report/summary.json" ]] || fail "no merged report in $work/c1/report"
[[ "$(cat "$work/c1/report/merge_exit")" == 0 ]] || fail "the merge of 4 shards had runs missing: $(cat "$work/c1/merge.txt")"
n=$(ls "$work/c1/cells/fixture"/*.yaml | wc -l)
[[ "$n" -eq 8 ]] || fail "the generation job made $n cells, not 8"
# --status counts the runs from the shards' logs: all 8 done, none running.
"$src/scripts/campaign" --status "$work/c1" > "$work/c1_status.txt"
grep -q "runs: 8 of 8 done" "$work/c1_status.txt" || fail "--status did not count 8 runs done: $(cat "$work/c1_status.txt")"
grep -q "no shard running" "$work/c1_status.txt" || fail "--status says a shard still runs: $(cat "$work/c1_status.txt")"

# 2. The same campaign on one machine, --jobs 2.
t2=$(date +%s.%N)
"$src/build/bin/capstan-run" eval --scenario "$work/c1/cells/fixture" --experiments 1 --seed 1 --jobs 2 --out "$work/whole" > "$work/whole.txt"
t3=$(date +%s.%N)
same_report "$work/whole/report/summary.json" "$work/c1/report/summary.json"

# 3. A second campaign over those cells, one shard cancelled as it starts.
"$src/scripts/campaign" --scenario-dir "$work/c1/cells/fixture" --shards 4 --out "$work/c2" > "$work/c2.txt"
array=$(cat "$work/c2/array_job")
scancel "${array}_1"   # array task 1 is shard 2 of 4
wait_job "$(cat "$work/c2/merge_job")"
[[ "$(cat "$work/c2/report/merge_exit")" == 1 ]] || fail "the merge with a cancelled shard did not say runs were missing"
grep -q "runs missing" "$work/c2/merge.txt" || fail "the merged report does not list the missing runs"
grep -q "shard 2/4" "$work/c2/merge.txt" || fail "the merged report does not name shard 2/4"
"$src/scripts/campaign" --status "$work/c2" | tee "$work/c2_status.txt"
grep -q "missing shards: 2" "$work/c2_status.txt" || fail "--status does not name shard 2 as missing"
"$src/scripts/campaign" --resume "$work/c2" | tee "$work/c2_resume.txt"
grep -q "resubmitted shards 2 of 4" "$work/c2_resume.txt" || fail "--resume did not resubmit shard 2 alone"
wait_job "$(cat "$work/c2/merge_job")"
[[ "$(cat "$work/c2/report/merge_exit")" == 0 ]] || fail "after --resume runs are still missing: $(cat "$work/c2/merge.txt")"
same_report "$work/whole/report/summary.json" "$work/c2/report/summary.json"

# 4. The figures: the campaign's wall against --jobs 2, and the
# scheduler's latency per shard (submission or the previous task's end to
# the task's start, from Slurm's own times).
gen_end=$(sed -n 's/^capstan generation ended //p' "$work/c1/logs"/generate-*.out)
[[ -n "$gen_end" ]] || fail "the generation job's log has no end time"
runs_s=$(echo "$t1 $gen_end" | awk '{printf "%.1f", $1 - $2}')
local_s=$(echo "$t3 $t2" | awk '{printf "%.1f", $1 - $2}')
per_shard=$(echo "$runs_s $local_s" | awk '{printf "%.1f", ($1 - $2) / 4}')
# Each task's own start after the generation ended or after the task it
# waited for (2 run at once on 2 cores): the scheduler's latency.
starts=$(sed -n 's/^capstan shard [0-9]*\/4 started //p' "$work/c1/logs"/task-*.out | sort -n)
ends=$(sed -n 's/^capstan shard [0-9]*\/4 ended //p' "$work/c1/logs"/task-*.out | sort -n)
latency=$(echo "$gen_end" $starts $ends | awk '{g=$1; n=(NF-1)/2; for(i=0;i<n;i++){s[i]=$(2+i); e[i]=$(2+n+i)}
  m=0; for(i=0;i<n;i++){ ready = (i<2) ? g : e[i-2]; d = s[i]-ready; if (d>m) m=d } printf "%.2f", m}')
echo "cluster: 8 runs in 4 shards took $runs_s s after the generation (${local_s} s with --jobs 2 on one machine):"
echo "  $per_shard s per shard over --jobs 2; the longest a task waited for the scheduler: $latency s"
awk -v l="$latency" 'BEGIN { exit !(l < 5.0) }' || fail "a shard waited $latency s for the scheduler (bar 5 s)"
echo "PASS"
