#!/usr/bin/env bash
# The run registry on a network file system that this test makes: one folder exported by an SFTP server,
# mounted twice with sshfs (FUSE) as two nodes. Through both mounts at once, eight jobs of every stage
# (collect, depth_train, rl_train, evaluate in two shards, evaluate merge) record into one registry; then
# the report counts every run, `registry fold` writes them into the file once (twice adds nothing), and
# the file passes SQLite's integrity check. One rl_train killed (SIGKILL) mid-run leaves a registry that
# reads, and its --resume completes the same row.
#   shared_fs_test.sh BIN_DIR        skipped (exit 77) where FUSE, sshfs or the SFTP server is missing
set -euo pipefail
bin=$(cd "$1" && pwd)
root=$(cd "$(dirname "$0")/../.." && pwd)
skip() { echo "SKIPPED: $*"; exit 77; }
. "$root/tests/workflow/sshfs_mount.sh"
if why=$(sshfs_missing); then skip "$why"; fi

mkdir -p "${TMPDIR:-/tmp}"
scratch=$(mktemp -d "${TMPDIR:-/tmp}/dcuprl_shared_fs.XXXXXX")
failures=0
cleanup() {
  for m in "$scratch/node1" "$scratch/node2"; do sshfs_unmount "$m"; done
  if [ "$failures" -eq 0 ]; then rm -rf "$scratch"; else echo "shared_fs_test.sh: outputs kept in $scratch" >&2; fi
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; failures=$((failures + 1)); }

# One export, two mounts: two nodes (tests/workflow/sshfs_mount.sh).
export_dir="$scratch/export"
for node in node1 node2; do
  sshfs_mount "$export_dir" "$scratch/$node" "$scratch" || skip "sshfs cannot mount here: $(tail -n 3 "$scratch/sshfs.log")"
done
fs_type=$(stat -f -c %T "$scratch/node1")
case "$fs_type" in fuse*) ;; *) fail "the mount is $fs_type, not FUSE" ;; esac

smoke="$root/assets/configs/smoke.yaml"
node_of() { if [ $(($1 % 2)) -eq 0 ]; then echo "$scratch/node1"; else echo "$scratch/node2"; fi; }
registry_of() { echo "$(node_of "$1")/registry.sqlite"; }  # one file, reached through either node
# in_parallel NAME COUNT COMMAND...: COUNT copies at once, copy i with $i in the command; every one must exit 0.
in_parallel() {
  local name=$1 count=$2
  shift 2
  local pids=() i
  for ((i = 0; i < count; i++)); do
    (export i; eval "$*") > "$scratch/$name.$i.log" 2>&1 &
    pids+=($!)
  done
  for ((i = 0; i < count; i++)); do
    wait "${pids[$i]}" || fail "$name $i exited $?: $(tail -n 5 "$scratch/$name.$i.log")"
  done
}
N=8
c="--config $smoke --threads 1"
in_parallel collect $N '"$bin/collect" $c --registry "$(registry_of $i)" --world stage1 --seed $((i + 1)) --sequences 2 --length 12 --out "$(node_of $i)/data/c$i.h5"'
grep -q "records mode: on fuse" "$scratch/collect.0.log" || fail "collect did not say it records in records mode on fuse: $(grep -m1 'run registry' "$scratch/collect.0.log")"
in_parallel depth $N '"$bin/depth_train" pretrain $c --registry "$(registry_of $((i + 1)))" --data "$(node_of $i)/data/c$i.h5" --out "$(node_of $((i + 1)))/depth/d$i.pt"'
in_parallel rl $N '"$bin/rl_train" $c --registry "$(registry_of $i)" --method depth_cuprl --world stage1 --depth-model "$(node_of $((i + 1)))/depth/d$i.pt" --seed $((i + 1)) --out "$(node_of $i)/rl/a$i"'
in_parallel shard $((2 * N)) '"$bin/evaluate" run $c --registry "$(registry_of $i)" --agent "$(node_of $((i / 2)))/rl/a$((i / 2))" --world stage1 --shard $((i % 2))/2 --out "$(node_of $i)/eval/e$((i / 2)).shards/$((i % 2))"'
in_parallel merge $N '"$bin/evaluate" merge "$(node_of $((2 * i)))/eval/e$i.shards/0" "$(node_of $((2 * i + 1)))/eval/e$i.shards/1" --registry "$(registry_of $((i + 1)))" --out "$(node_of $i)/eval/e$i"'

# The killed job: an agent with more decisions, SIGKILLed once it has recorded some, then resumed.
killed="$scratch/node2/rl/killed"
"$bin/rl_train" $c --registry "$scratch/node2/registry.sqlite" --method depth_cuprl --world stage1 --depth-source groundtruth \
  --depth-model "$scratch/node2/depth/d0.pt" --seed 9 --steps 300 --out "$killed" > "$scratch/killed.log" 2>&1 &
pid=$!
for _ in $(seq 1 240); do
  grep -q "steps (" "$scratch/killed.log" 2> /dev/null && [ -d "$killed/checkpoint" ] && break
  sleep 0.5
done
kill -9 "$pid" 2> /dev/null || fail "the job to kill had already ended: $(tail -n 3 "$scratch/killed.log")"
wait "$pid" 2> /dev/null || true
"$bin/registry" check --registry "$scratch/node1/registry.sqlite" > "$scratch/check_killed.txt" 2>&1 ||
  fail "the registry after a SIGKILL does not read: $(tail -n 5 "$scratch/check_killed.txt")"
grep -q "rl_train .*1 running" "$scratch/check_killed.txt" || fail "the killed run is not the one running row: $(cat "$scratch/check_killed.txt")"
"$bin/rl_train" $c --registry "$scratch/node1/registry.sqlite" --method depth_cuprl --world stage1 --depth-source groundtruth \
  --depth-model "$scratch/node2/depth/d0.pt" --seed 9 --steps 300 --out "$killed" --resume > "$scratch/resumed.log" 2>&1 || fail "the resumed run failed: $(tail -n 5 "$scratch/resumed.log")"

# Every record once, seen by the report and kept by the fold.
# The two nodes' paths differ here (a cluster mounts the same path everywhere), and a report counts the
# evaluations under its --runs folder: through each node, half of them, the registry read through that node.
for node in node1 node2; do
  "$bin/evaluate" report --config "$smoke" --registry "$scratch/$node/registry.sqlite" --runs "$scratch/$node" \
    --out "$scratch/$node/report" --no-videos > "$scratch/report_$node.log" 2>&1 || fail "the report failed: $(tail -n 5 "$scratch/report_$node.log")"
  grep -q "($((N / 2)) evaluations," "$scratch/report_$node.log" ||
    fail "the report through $node does not count $((N / 2)) evaluations: $(grep -m2 evaluations "$scratch/report_$node.log")"
done
"$bin/registry" fold --registry "$scratch/node1/registry.sqlite" > "$scratch/fold1.log" 2>&1 || fail "fold: $(tail -n 3 "$scratch/fold1.log")"
"$bin/registry" fold --registry "$scratch/node2/registry.sqlite" > "$scratch/fold2.log" 2>&1 || fail "second fold: $(tail -n 3 "$scratch/fold2.log")"
grep -q "folded 0 lines" "$scratch/fold2.log" || fail "a second fold found more to fold: $(tail -n 1 "$scratch/fold2.log")"
cp "$export_dir/registry.sqlite" "$scratch/registry_copy.sqlite"  # the file itself, read on the server's disk
q() { sqlite3 "$scratch/registry_copy.sqlite" "$1"; }
[ "$(q 'PRAGMA integrity_check;')" = ok ] || fail "integrity_check: $(q 'PRAGMA integrity_check;')"
expect_runs() {  # expect_runs STAGE COUNT
  local n distinct unfinished
  n=$(q "SELECT count(*) FROM runs WHERE stage='$1';")
  distinct=$(q "SELECT count(DISTINCT name) FROM runs WHERE stage='$1';")
  unfinished=$(q "SELECT count(*) FROM runs WHERE stage='$1' AND status!='finished';")
  [ "$n" -eq "$2" ] && [ "$distinct" -eq "$2" ] || fail "$1: $n rows ($distinct names) in the registry, expected $2"
  [ "$unfinished" -eq 0 ] || fail "$1: $unfinished rows not finished"
}
expect_runs collect $N
expect_runs depth_pretrain $N
expect_runs rl_train $((N + 1))
expect_runs evaluate $((3 * N))
episodes=$(q "SELECT count(*) FROM episodes;")
per_run=$(q "SELECT count(*) FROM episodes e JOIN runs r ON r.id = e.run_id WHERE r.name LIKE '%/eval/e_';")
[ "$per_run" -eq $((N * 4)) ] || fail "the merged evaluations hold $per_run episode rows, expected $((N * 4))"
[ "$episodes" -eq $((N * 8)) ] || fail "$episodes episode rows, expected $((N * 8)) (shards and merges, 4 episodes each)"
lineage=$(q "SELECT count(*) FROM run_inputs i JOIN runs r ON r.id = i.run_id WHERE r.stage='depth_pretrain' AND i.input_run_id IN (SELECT id FROM runs WHERE stage='collect');")
[ "$lineage" -eq $N ] || fail "$lineage depth runs name their data's collect run, expected $N"
[ "$failures" -eq 0 ] && echo "shared_fs_test.sh: $N jobs of every stage through two sshfs mounts, a killed and resumed run: every record once"
exit "$((failures > 0))"
