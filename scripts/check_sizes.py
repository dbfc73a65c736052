#!/usr/bin/env python3
"""Layout limits of the library code (issue 11): no non-test file in crates/*/src
longer than 900 lines, no non-test function longer than 150. Exits 1 and lists
the offenders otherwise. Test code (a trailing `#[cfg(test)] mod ...`, or a
tests.rs module) does not count."""
import os, re, sys
bad = []
os.chdir(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
for root, _, files in os.walk("crates"):
    if "/src" not in root + "/": continue
    for f in files:
        if not f.endswith(".rs"): continue
        p = os.path.join(root, f)
        lines = open(p).read().split("\n")
        # non-test part: up to a line '#[cfg(test)]' followed by 'mod tests'
        end = len(lines)
        for i, l in enumerate(lines):
            if l.strip() == "#[cfg(test)]" and i + 1 < len(lines) and re.match(r"\s*mod \w+", lines[i+1]):
                end = i; break
        if f == "tests.rs": end = 0
        code = lines[:end]
        if len(code) > 900: bad.append(f"{p}: {len(code)} lines")
        # functions: a line matching fn at indentation k, ends at the first line '}' at same indentation
        for i, l in enumerate(code):
            m = re.match(r"^(\s*)(pub(\([^)]*\))? )?(const )?(unsafe )?(fn) (\w+)", l)
            if not m: continue
            ind = m.group(1)
            for j in range(i + 1, len(code)):
                if code[j] == ind + "}":
                    n = j - i + 1
                    if n > 150: bad.append(f"{p}:{i+1} fn {m.group(7)}: {n} lines")
                    break
if bad:
    print("layout limits exceeded:\n" + "\n".join(bad), file=sys.stderr)
    sys.exit(1)
print("check_sizes: every file <= 900 lines, every function <= 150 lines")
