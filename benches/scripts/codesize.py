#!/usr/bin/env python3
"""Code size of a function and of everything it calls, from a firmware ELF.

usage: codesize.py LLVM_BIN_DIR ELF SYMBOL_SUBSTRING[>CALLEE_SUBSTRING] [--list]

Walks the static call graph (`bl`/`b.w`/`blx` targets in `llvm-objdump -d`) from every
function whose demangled name contains SYMBOL_SUBSTRING and sums the symbol sizes of
everything reachable (`llvm-nm -S`). Prints: bytes of the root(s), bytes reachable in
total, and the reachable functions with their sizes (--list).
"""
import re
import subprocess
import sys

bindir, elf, needle = sys.argv[1], sys.argv[2], sys.argv[3]
listing = "--list" in sys.argv

nm = subprocess.run([f"{bindir}/llvm-nm", "--demangle", "-S", "--defined-only", elf],
                    capture_output=True, text=True, check=True).stdout
sizes, names = {}, {}
for line in nm.splitlines():
    parts = line.split(maxsplit=3)
    if len(parts) == 4 and parts[2] in "tTwW":
        addr, size = int(parts[0], 16) & ~1, int(parts[1], 16)
        sizes[addr] = size
        names[addr] = parts[3]

dis = subprocess.run([f"{bindir}/llvm-objdump", "-d", "--no-show-raw-insn", elf],
                     capture_output=True, text=True, check=True).stdout
calls, current = {}, None
head = re.compile(r"^([0-9a-f]+) <(.*)>:$")
call = re.compile(r"\s(?:bl|blx|b\.w|b)\s+0x([0-9a-f]+)")
for line in dis.splitlines():
    m = head.match(line)
    if m:
        current = int(m.group(1), 16)
        calls.setdefault(current, set())
        continue
    m = call.search(line)
    if m and current is not None:
        target = int(m.group(1), 16)
        if target in sizes and target != current:
            calls[current].add(target)

if ">" in needle:
    # "OUTER>INNER": the function(s) named INNER that a function named OUTER calls directly
    # (to pick one instantiation of a generic function).
    outer, inner = needle.split(">", 1)
    roots = sorted({c for a, n in names.items() if outer in n
                    for c in calls.get(a, ()) if inner in names[c]})
else:
    roots = [a for a, n in names.items() if needle in n]
if not roots:
    sys.exit(f"no symbol contains {needle!r}")
seen, todo = set(), list(roots)
while todo:
    a = todo.pop()
    if a in seen:
        continue
    seen.add(a)
    todo.extend(calls.get(a, ()))
root_bytes = sum(sizes[a] for a in roots)
total = sum(sizes[a] for a in seen)
print(f"{needle}: {root_bytes} bytes in {len(roots)} root function(s), "
      f"{total} bytes with the {len(seen) - len(roots)} function(s) it calls")
if listing:
    for a in sorted(seen, key=lambda a: -sizes[a]):
        print(f"  {sizes[a]:6} {names[a][:110]}")
