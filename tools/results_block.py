#!/usr/bin/env python3
"""The README's and the docs pages' copies of a kept report's tables, made from the report, never typed.

  results_block.py write NAME   replace the block <!-- results NAME --> ... <!-- /results NAME --> of
                                README.md and of every docs/*.md that has one with the over-seeds tables of
                                docs/results/NAME/report/summary.md
  results_block.py refresh NAME the same where a page has such a block, and nothing (no error) where none has:
                                what the commands that write docs/results/NAME/ call
  results_block.py check        every such block equals what `write` would put there

A block holds, per world, the report's "Over training seeds" table (or, while the kept parts give one seed a
world, its "Results on" table), then its Runs table (each part's revision, machine, dates and wall time) under
the header's parts and hours, then the line that names its source. Where docs/results/NAME/ holds a
table.md instead of a report (tools/bench/compare_reference.sh, bench_roofline or tools/bench/keep_bench.py
--out), the block is that file's table and notes, then the line naming it. Links are relative to the page.
"""
import os
import re
import sys

root = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
pages = [os.path.join(root, "README.md")] + sorted(
    os.path.join(root, "docs", f) for f in os.listdir(os.path.join(root, "docs")) if f.endswith(".md"))
BLOCK = re.compile(r"(<!-- results (\S+) -->\n)(.*?)(<!-- /results \2 -->)", re.S)


def table_file_block(path, page):
    lines = open(path, encoding="utf-8").read().splitlines()
    table = [line for line in lines if line.startswith("|")]
    notes = [line for line in lines if line.startswith("¹")]
    body = table + ([""] + notes if notes else [])
    written = next((line for line in lines if line.startswith("Written ")), "")
    when = re.match(r"Written (\S+)", written)
    rel = os.path.relpath(path, os.path.dirname(page))
    return "\n".join(body) + f"\n\nFrom [{rel}]({rel}) (written {when.group(1) if when else '?'}; revision, machine and command there).\n"


def block_text(name, page):
    table_file = os.path.join(root, "docs", "results", name, "table.md")
    if os.path.exists(table_file):
        return table_file_block(table_file, page)
    path = os.path.join(root, "docs", "results", name, "report", "summary.md")
    text = open(path, encoding="utf-8").read()
    written = re.search(r"^Written (\S+) from", text, re.M)
    out = []
    for world, body in re.findall(r"^## Over training seeds \(rliable\) on (\S+)\n\n(.*?)(?=^## |\Z)", text, re.M | re.S):
        table = [line for line in body.splitlines() if line.startswith("|")]
        table = table[: next((i for i in range(1, len(table)) if table[i].count("|") != table[0].count("|")), len(table))]
        out.append(f"**{world}**, over training seeds:\n\n" + "\n".join(table) + "\n")
    if not out:  # one training seed so far: the per-agent table
        for world, body in re.findall(r"^## Results on (\S+)\n\n(.*?)(?=^## |\Z)", text, re.M | re.S):
            table = [line for line in body.splitlines() if line.startswith("|")]
            out.append(f"**{world}**, one training seed so far:\n\n" + "\n".join(table) + "\n")
    if not out:
        raise SystemExit(f"results_block.py: {path}: no 'Over training seeds' or 'Results on' table")
    # How the numbers were made: the header's parts and hours, and each part's revision, machine, dates and time.
    header = re.search(r"^Profile: .*?(Parts present: .*?)\.?$", text, re.M)
    runs = re.search(r"^## Runs\n\n((?:\|.*\n)+)", text, re.M)
    if runs:
        out.append("**Runs**" + (f" ({header.group(1)})" if header else "") +
                   ":\n\n" + runs.group(1))
    rel = os.path.relpath(path, os.path.dirname(page))
    out.append(f"From [{rel}]({rel}) (written {written.group(1) if written else '?'} by `tools/keep_results.sh`).\n")
    return "\n".join(out)


def main():
    if len(sys.argv) == 3 and sys.argv[1] in ("write", "refresh"):
        name = sys.argv[2]
        written = 0
        for page in pages:
            text = open(page, encoding="utf-8").read()
            if f"<!-- results {name} -->" not in text:
                continue
            text = BLOCK.sub(lambda m: m.group(1) + block_text(name, page) + m.group(4) if m.group(2) == name else m.group(0), text)
            with open(page + ".partial", "w", encoding="utf-8") as f:
                f.write(text)
            os.replace(page + ".partial", page)
            written += 1
        if not written and sys.argv[1] == "write":
            raise SystemExit(f"results_block.py: neither README.md nor docs/*.md has a block <!-- results {name} --> ... "
                             f"<!-- /results {name} -->")
    elif len(sys.argv) == 2 and sys.argv[1] == "check":
        stale = []
        for page in pages:
            for m in BLOCK.finditer(open(page, encoding="utf-8").read()):
                if m.group(3) != block_text(m.group(2), page):
                    stale.append(m.group(2))
                    print(f"{os.path.relpath(page, root)}: the block 'results {m.group(2)}' differs from docs/results/"
                          f"{m.group(2)}/ (tools/results_block.py write {m.group(2)})")
        sys.exit(1 if stale else 0)
    else:
        raise SystemExit(__doc__)


main()
