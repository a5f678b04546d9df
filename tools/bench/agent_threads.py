#!/usr/bin/env python3
"""Two one-thread agents side by side against one agent on two threads, and where each run's time goes:

  tools/bench/agent_threads.py --depth-model runs/quick/depth/finetune.pt [--steps 2000] [--bin build/bin]
                               [--config assets/configs/compare.yaml] [--out docs/results/agent-threads]

Runs `rl_train --method depth_cuprl --threads 1` for seeds 1 and 2 at once, then seed 1 alone with
`--threads 2` (run it with nothing else on the CPU), each in a scratch folder of its own, and writes
OUT/table.md (each run's wall time and rl_train's own wall time by phase, the decisions per second of each
arrangement and their ratio) and OUT/results.json, both to *.partial and renamed. Where README.md or a docs
page has a block <!-- results NAME -->, tools/results_block.py rewrites it.
"""
import argparse
import datetime
import json
import os
import re
import shlex
import subprocess
import sys
import tempfile
import time

PHASES = re.compile(r"wall time of this run's (\d+) steps by phase: (.*)$", re.M)
PHASE = re.compile(r"([a-z ()]+?) ([0-9.]+) s \(\d+ %\)")


def machine_text():
    cpu = next((line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name")), "unknown CPU")
    mem_gib = int(open("/proc/meminfo").readline().split()[1]) / 1024 / 1024
    return f"{cpu}, {os.cpu_count()} cores, {mem_gib:.0f} GiB"


def start(args, scratch, seed, threads):
    name = f"seed{seed}_threads{threads}"
    cmd = [os.path.join(args.bin, "rl_train"), "--config", args.config, "--method", "depth_cuprl", "--world", "stage1",
           "--depth-model", args.depth_model, "--steps", str(args.steps), "--threads", str(threads), "--seed", str(seed),
           "--out", os.path.join(scratch, name), "--registry", os.path.join(scratch, name + ".sqlite"), "--quiet"]
    log = open(os.path.join(scratch, name + ".log"), "w")
    return name, subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT), cmd


def finish(runs, scratch):
    out = []
    for name, proc, cmd in runs:
        if proc.wait() != 0:
            sys.exit(f"agent_threads.py: {shlex.join(cmd)} failed; its log: {os.path.join(scratch, name + '.log')}")
        text = open(os.path.join(scratch, name + ".log")).read()
        found = PHASES.search(text)
        if not found:
            sys.exit(f"agent_threads.py: {name}.log has no line 'wall time of this run's ... by phase'")
        out.append({"run": name, "phases_s": {k.strip(): float(v) for k, v in PHASE.findall(found.group(2))}})
    return out


def group(args, scratch, members):
    began = time.monotonic()
    runs = finish([start(args, scratch, seed, threads) for seed, threads in members], scratch)
    wall_s = time.monotonic() - began
    return {"wall_s": wall_s, "runs": runs, "decisions_per_s": len(members) * args.steps / wall_s}


def table(args, side, alone, revision, written):
    phases = list(alone["runs"][0]["phases_s"])
    lines = ["# Two one-thread agents side by side against one 2-thread agent", "",
             f"Written {written} by `{' '.join(sys.argv)}` at revision {revision}; {machine_text()}. "
             f"`rl_train --method depth_cuprl` on stage1, predicted depth, {args.steps} decisions a run "
             f"({os.path.basename(args.config)}); seconds from each run's own phase line.", "",
             "| arrangement | run | " + " | ".join(phases) + " | wall of the arrangement (s) | decisions/s |",
             "|---|---|" + "---:|" * (len(phases) + 2)]
    for label, g in (("two at once, 1 thread each", side), ("alone, 2 threads", alone)):
        for r in g["runs"]:
            cells = " | ".join(f"{r['phases_s'].get(p, 0):.1f}" for p in phases)
            lines.append(f"| {label} | {r['run']} | {cells} | {g['wall_s']:.1f} | {g['decisions_per_s']:.1f} |")
    lines += ["", f"Side by side: **{side['decisions_per_s'] / alone['decisions_per_s']:.2f} x** the decisions per second of one 2-thread agent."]
    return "\n".join(lines) + "\n"


def write_atomically(path, text):
    with open(path + ".partial", "w") as f:
        f.write(text)
    os.replace(path + ".partial", path)


def main():
    root = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--depth-model", required=True)
    p.add_argument("--steps", type=int, default=2000)
    p.add_argument("--bin", default=os.path.join(root, "build", "bin"))
    p.add_argument("--config", default=os.path.join(root, "assets", "configs", "compare.yaml"))
    p.add_argument("--out", default=os.path.join(root, "docs", "results", "agent-threads"))
    args = p.parse_args()
    for path, what in ((args.depth_model, "--depth-model"), (args.config, "--config")):
        if not os.path.isfile(path):
            sys.exit(f"agent_threads.py: {what} {path}: no such file")
    revision = subprocess.run([os.path.join(args.bin, "rl_train"), "--version"], capture_output=True, text=True, check=True).stdout.strip()
    written = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    with tempfile.TemporaryDirectory(prefix="agent_threads.") as scratch:
        side = group(args, scratch, [(1, 1), (2, 1)])
        alone = group(args, scratch, [(1, 2)])
    os.makedirs(args.out, exist_ok=True)
    write_atomically(os.path.join(args.out, "results.json"), json.dumps(
        {"written": written, "revision": revision, "machine": machine_text(), "command": sys.argv, "steps": args.steps,
         "side_by_side": side, "alone": alone, "ratio": side["decisions_per_s"] / alone["decisions_per_s"]}, indent=1) + "\n")
    write_atomically(os.path.join(args.out, "table.md"), table(args, side, alone, revision, written))
    print(open(os.path.join(args.out, "table.md")).read())
    subprocess.run([sys.executable, os.path.join(root, "tools", "results_block.py"), "refresh", os.path.basename(args.out)], check=True)


if __name__ == "__main__":
    main()
