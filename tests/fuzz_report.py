"""Print the table of a fuzz run from the JSON lines that tests/test_fuzz.py appends to $FOOTSEE_FUZZ_REPORT.

Usage: ``python tests/fuzz_report.py REPORT.jsonl`` (``make fuzz`` does this).
"""

from __future__ import annotations

import json
import sys

COLUMNS = ("inputs", "accepted", "refused", "non-domain", "garbage", "hang")


def main(path: str) -> int:
    lines = [json.loads(line) for line in open(path) if line.strip()]
    rows = [r for r in lines if "reader" in r]
    print(f"{'reader':10s}" + "".join(f"{c:>12s}" for c in COLUMNS))
    for r in sorted(rows, key=lambda r: r["reader"]):
        print(f"{r['reader']:10s}" + "".join(f"{r.get(c, 0):>12,d}" for c in COLUMNS))
        for kind, sigs in r.get("signatures", {}).items():
            for s in sigs:
                print(f"    {kind}: {s}")
    for k in (r for r in lines if "kills" in r):
        print(f"kill-safe saves: {k['kills']} kills, {k['mid_write']} mid-write, temporary files left after "
              f"the next save: {k['left_after_next_save']}, versions seen {k['versions_seen']}")
    bad = sum(r.get(c, 0) for r in rows for c in ("non-domain", "garbage", "hang"))
    print(f"non-domain exceptions, garbage accepted and hangs in all: {bad}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
