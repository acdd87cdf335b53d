#!/usr/bin/env bash
# The Slurm recipes of docs/cluster.md under a real single-node Slurm (scripts/slurm/local-cluster:
# munged, slurmctld and slurmd of this machine, started here and stopped after):
#   - scripts/slurm/submit-eval on the smoke suite (x 2 repetitions) in 3 shards and the merge:
#     the merged results equal a one-process eval's, record for record; one shard is requeued
#     (scontrol requeue) after its first route and resumes, keeping that route as it was;
#   - scripts/slurm/submit-collect on the smoke suite in 3 shards and the merge: the dataset of a
#     one-process collect, byte for byte.
# Every wait is bounded. Exit 77 (ctest's SKIP_RETURN_CODE) where a Slurm cannot start here, with
# the reason.
#
#   tests/cluster/slurm_test.sh ROADSCHOOL_BINARY SOURCE_DIR     (make cluster-test)
#   SLURM_TEST_CPUS=1 ...: the node's CPUs (default 2); SLURM_TEST_DAGGER=1 ...: also submit-dagger
#   (one tiny round)
set -euo pipefail

if (($# < 2)); then
  sed -n '2,16p' "$0" >&2
  exit 2
fi
bin=$(realpath "$1")
src=$(realpath "$2")
python=/usr/bin/python3

# outside: a scratch folder and the cluster, then this script again inside it
if [[ ${ROADSCHOOL_SLURM_TEST_INSIDE:-} != 1 ]]; then
  scratch=$(mktemp -d -t roadschool_slurm_XXXXXX)
  chmod 755 "$scratch"
  trap 'rm -rf "$scratch"' EXIT
  set +e
  ROADSCHOOL_SLURM_TEST_INSIDE=1 "$src/scripts/slurm/local-cluster" --cpus "${SLURM_TEST_CPUS:-2}" \
    "$scratch/cluster" "$0" "$bin" "$src" "$scratch"
  rc=$?
  set -e
  if ((rc == 77)); then
    echo "slurm_test: SKIPPED: no Slurm can run on this machine (the reason above); the Slurm recipes were not tested" >&2
  fi
  exit "$rc"
fi

scratch=$3
cpus=$(sinfo -h -o %c)
start=$SECONDS
deadline=$((SECONDS + ${SLURM_TEST_SECONDS:-360}))
work=$scratch/work
mkdir -p "$work"
cd "$work"  # the jobs start here and write their logs here
suite=$src/scenarios/smoke.yaml
export ROADSCHOOL=$bin

fail() {
  echo "slurm_test: FAILED: $*" >&2
  squeue >&2 || true
  for f in "$work"/slurm-*.out; do
    [[ -f $f ]] && { echo "== $f" >&2; tail -n 15 "$f" >&2; }
  done
  tail -n 5 "$scratch/cluster/log/slurmctld.log" >&2 || true
  exit 1
}
now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$(now)" 'BEGIN {printf "%.1f", b - a}'; }
# a job's state (COMPLETED, FAILED, PENDING, ...) and its scontrol line
job_field() { scontrol show job "$1" -o 2>/dev/null | tr ' ' '\n' | sed -n "s/^$2=//p" | head -n 1; }
# waits (bounded) for a job to end; fails unless it completed with exit code 0
wait_job() {
  local id=$1 what=$2 state
  while ((SECONDS < deadline)); do
    state=$(job_field "$id" JobState)
    case $state in
      COMPLETED) [[ $(job_field "$id" ExitCode) == 0:0 ]] && return 0 || fail "$what (job $id) exit code $(job_field "$id" ExitCode)" ;;
      FAILED | CANCELLED* | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY | BOOT_FAIL | DEADLINE | PREEMPTED)
        fail "$what (job $id) ended $state ($(job_field "$id" Reason))" ;;
    esac
    sleep 0.2
  done
  fail "$what (job $id) not done within the test's time (state ${state:-unknown})"
}
records() { "$python" -c 'import json, sys; print(len(json.load(open(sys.argv[1]))["_checkpoint"]["records"]))' "$1" 2>/dev/null || echo 0; }

# ---- the one-process runs to compare with (a collect and an eval at once, a core each) ----
t=$(now)
"$bin" collect --suite "$suite" --out "$work/one/data" --max-steps 40 >"$work/one-collect.log" 2>&1 &
one_collect=$!
"$bin" eval --suite "$suite" --agent teacher --track privileged --repetitions 2 --out "$work/one/results.json" \
  --quiet >"$work/one-eval.log" 2>&1 || fail "the one-process eval: $(tail -n 2 "$work/one-eval.log")"
wait "$one_collect" || fail "the one-process collect: $(tail -n 2 "$work/one-collect.log")"
echo "slurm_test: one process: eval of 6 routes and collect of 3 episodes in $(elapsed "$t") s" >&2

# ---- eval: 3 shards, one requeued after its first route, then the merge ----
t=$(now)
read -r shards merge < <("$src/scripts/slurm/submit-eval" "$suite" teacher 3 "$work/results/smoke" \
  --track privileged --repetitions 2) || fail "submit-eval"
[[ -n ${merge:-} ]] || fail "submit-eval printed no job ids"
shard1=$work/results/smoke.shard1.json
while (($(records "$shard1") < 1)); do
  ((SECONDS < deadline)) || fail "shard 1 wrote no route within the test's time"
  sleep 0.1
done
first=$("$python" -c 'import json, sys; print(json.load(open(sys.argv[1]))["_checkpoint"]["records"][0]["meta"]["duration_system"])' "$shard1")
[[ $(records "$shard1") == 1 ]] || fail "shard 1 finished before it could be requeued"
scontrol requeue "${shards}_1" || fail "scontrol requeue ${shards}_1 (shard 1 was running its second route)"
echo "slurm_test: requeued shard 1/3 (array task ${shards}_1) with 1 of its 2 routes done" >&2
# Slurm holds a requeued job back (BeginTime, about 2 minutes): once it is pending, release it now
while [[ $(job_field "${shards}_1" JobState) != PENDING ]]; do
  ((SECONDS < deadline)) || fail "the requeued shard did not go back to pending"
  sleep 0.2
done
scontrol update JobId="${shards}_1" StartTime=now || fail "scontrol update StartTime=now"
wait_job "$merge" "the eval merge"
eval_s=$(elapsed "$t")
[[ $(job_field "${shards}_1" Restarts) == 1 ]] || fail "shard 1 was not restarted (Restarts=$(job_field "${shards}_1" Restarts))"
grep -q "1 already done" "$work"/slurm-roadschool-eval-"${shards}"_1.out ||
  fail "the requeued shard did not resume (its log: $(tail -n 3 "$work"/slurm-roadschool-eval-"${shards}"_1.out))"
"$python" - "$work/one/results.json" "$work/results/smoke.json" "$first" <<'EOF' || fail "the merged results differ from the one-process run's"
import json, sys
one, merged = (json.load(open(f)) for f in sys.argv[1:3])
def records(j):
    out = []
    for r in j["_checkpoint"]["records"]:
        r = json.loads(json.dumps(r))
        r["meta"].pop("duration_system")  # wall time
        r["roadschool"].pop("run_log")    # a path
        out.append(r)
    return out
a, b = records(one), records(merged)
assert len(a) == 6 and len(b) == 6, (len(a), len(b))
for x, y in zip(a, b):
    assert x == y, "record %s differs: %s" % (x["index"], json.dumps([x, y])[:2000])
for key in ("progress", "global_record"):
    x, y = one["_checkpoint"][key], merged["_checkpoint"][key]
    if key == "global_record":
        x, y = x["scores_mean"], y["scores_mean"]
    assert x == y, (key, x, y)
assert one["values"] == merged["values"], (one["values"], merged["values"])
assert merged["entry_status"] == "Finished", merged["entry_status"]
# the route the requeued shard had finished was kept, not redone (index 1: shard 1's first)
kept = [r for r in merged["_checkpoint"]["records"] if r["index"] == 1][0]["meta"]["duration_system"]
assert str(kept) == sys.argv[3], ("the requeued shard redid its finished route", kept, sys.argv[3])
print("slurm_test: the merged results equal the one-process run's, record for record (6 records; DS %s)"
      % merged["values"][0], file=sys.stderr)
EOF
echo "slurm_test: eval array: 6 routes (3 shards, one requeued) merged in $eval_s s on $cpus CPUs" >&2

# ---- collect: 3 shards into one folder, then the manifest ----
t=$(now)
read -r shards merge < <("$src/scripts/slurm/submit-collect" "$suite" 3 "$work/data/smoke" --max-steps 40) ||
  fail "submit-collect"
wait_job "$merge" "the collect merge"
collect_s=$(elapsed "$t")
diff <(ls "$work/one/data") <(ls "$work/data/smoke") >&2 || fail "the merged dataset's files differ from the one-process collect's"
for f in "$work"/one/data/*; do
  cmp "$f" "$work/data/smoke/$(basename "$f")" >&2 || fail "$(basename "$f") differs from the one-process collect's"
done
echo "slurm_test: collect array: 3 episodes (3 shards) merged in $collect_s s on $cpus CPUs: the one-process dataset, byte for byte" >&2

# ---- DAgger (SLURM_TEST_DAGGER=1; about 40 s more): round 0 by BC on that dataset, one round of 2
# collect shards driven by it, the manifest, the retraining on both datasets ----
if [[ ${SLURM_TEST_DAGGER:-0} == 1 ]]; then
  t=$(now)
  last=$(SBATCH_MEM_PER_NODE=1G "$src/scripts/slurm/submit-dagger" "$work/data/smoke" "$work/models/dagger.pt" 2 1 \
    --suite "$suite" --max-steps 20 --epochs 1 --batch 16) || fail "submit-dagger"
  wait_job "$last" "the DAgger round's training"
  [[ -f $work/models/dagger.pt && -f $work/models/dagger_rounds/round0.pt ]] || fail "no DAgger students"
  "$python" - "$work/models/dagger_rounds/round1/manifest.json" <<'EOF2' || fail "round 1's data"
import json, sys
m = json.load(open(sys.argv[1]))
assert m["episodes_count"] == 3 and m["student_frames"] > 0, m
assert m["config"]["driver"].endswith("round0.pt") and m["config"]["beta"] == 0.5, m["config"]
EOF2
  grep -q "6 episodes" "$work"/slurm-roadschool-train-"$last".out || fail "the retraining did not see both datasets"
  echo "slurm_test: DAgger: round 0, 1 round of 2 collect shards, its retraining on 6 episodes in $(elapsed "$t") s" >&2
fi
echo "slurm_test: passed in $((SECONDS - start)) s" >&2
