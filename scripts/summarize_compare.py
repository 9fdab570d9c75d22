"""Mean and spread over seeds of runs/compare/results.jsonl (written by scripts/compare_agents.sh)."""

import json
import statistics
import sys
from collections import defaultdict


def mean_std(records: list[dict], key: str, digits: int) -> str:
    values = [r[key] for r in records]
    return f"{statistics.mean(values):.{digits}f} ± {statistics.pstdev(values):.{digits}f}"


path = sys.argv[1] if len(sys.argv) > 1 else "runs/compare/results.jsonl"
rows = defaultdict(list)
for line in open(path):
    record = json.loads(line)
    rows[record["agent"]].append(record)
print("| policy | seeds | return (mean ± std) | eta kbit/J (mean ± std) | violations/episode | train wall s/seed |")
print("|---|---|---|---|---|---|")
for agent, records in rows.items():
    wall = [r["wall_s"] for r in records if "wall_s" in r]
    wall_text = f"{statistics.mean(wall):.0f}" if wall else "-"
    violations = statistics.mean(r["violations"] for r in records)
    print(f"| {agent} | {len(records)} | {mean_std(records, 'return', 1)} | {mean_std(records, 'eta', 3)} "
          f"| {violations:.2f} | {wall_text} |")
