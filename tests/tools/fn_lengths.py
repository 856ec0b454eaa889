#!/usr/bin/env python3
"""The longest functions outside tests, in lines from `fn` to its closing brace
(src/, python/src/, bench/, fuzz/fuzz_targets/; a file's `#[cfg(test)]` part is left
out). Prints those over LIMIT and the longest; exits 1 when any is over:

    python3 tests/tools/fn_lengths.py [LIMIT]      # LIMIT defaults to 120
"""

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
FN = re.compile(r"\s*(pub(\([^)]*\))?\s+)?(const\s+)?(async\s+)?(unsafe\s+)?fn\s+(\w+)")


def lengths(path):
    lines = path.read_text().split("\n")
    for i, line in enumerate(lines):
        if re.match(r"\s*#\[cfg\(test\)\]", line):
            return
        m = FN.match(line)
        if not m:
            continue
        depth, started = 0, False
        for j in range(i, len(lines)):
            code = re.sub(r'"(\\.|[^"\\])*"', '""', lines[j])
            code = re.sub(r"'(\\.|[^'\\])'", "''", code).split("//")[0]
            for ch in code:
                if ch == "{":
                    depth, started = depth + 1, True
                elif ch == "}":
                    depth -= 1
            if started and depth == 0:
                yield j - i + 1, f"{path.relative_to(ROOT)}:{i + 1}", m.group(6)
                break
            if not started and code.rstrip().endswith(";"):
                break


def main():
    limit = int(sys.argv[1]) if len(sys.argv) > 1 else 120
    found = []
    for d in ["src", "python/src", "bench", "fuzz/fuzz_targets"]:
        for f in sorted((ROOT / d).rglob("*.rs")):
            found.extend(lengths(f))
    found.sort(reverse=True)
    over = [f for f in found if f[0] > limit]
    for n, where, name in over:
        print(f"{n:5} {where} {name}")
    print(f"{len(over)} functions over {limit} lines of {len(found)}; the longest: {found[0][0]} lines, {found[0][2]} ({found[0][1]})")
    sys.exit(1 if over else 0)


if __name__ == "__main__":
    main()
