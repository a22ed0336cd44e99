#!/usr/bin/env python3
"""Compares the optimised code of two trees' program variants (scripts/kernel_code.sh's
output folders), kernel by kernel: whether the code is the same text, and where it is not,
how its instruction mix moved. Value numbers, metadata and names are left out, so two kernels
whose instructions are the same but in another order count as the same mix.

    scripts/kernel_code_diff.py BEFORE_OUT AFTER_OUT

Prints a line a variant and kernel whose code differs (instructions, vector instructions,
memory operations, branches, stack slots: before -> after), then a summary: how many kernels
are identical, how many have the same mix, and the largest change of each count. Exits 1 when
a variant is missing on one side or a kernel vanished.
"""
import collections
import pathlib
import re
import sys


def kernels(path):
    """Instruction counters of each function defined in an LLVM IR file."""
    result = {}
    current = None
    for line in path.read_text().splitlines():
        if line.startswith("define"):
            name = re.search(r"@([\w.]+)\(", line).group(1)
            current = result.setdefault(name, {"text": [], "mix": collections.Counter()})
            continue
        if current is None:
            continue
        if line.startswith("}"):
            current = None
            continue
        text = line.strip()
        if not text or text.startswith(";") or re.match(r"^[\w.]+:", text):
            continue
        # The instruction without value numbers and metadata: its text for identity.
        plain = re.sub(r"%[\w.]+", "%", re.sub(r", ![\w.]+ ![0-9]+", "", text))
        current["text"].append(plain)
        m = re.match(r"(?:% = )?(?:tail |musttail |notail )?(\w+)", plain)
        if not m:
            continue
        op = m.group(1)
        mix = current["mix"]
        mix["instructions"] += 1
        if "x float>" in plain or "x i32>" in plain or "x i1>" in plain:
            mix["vector"] += 1
        if op in ("load", "store"):
            mix["memory"] += 1
        if op in ("br", "switch"):
            mix["branches"] += 1
        if op == "alloca":
            mix["stack slots"] += 1
        if op == "call" and "llvm." not in plain:
            mix["calls"] += 1
    return result


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    before, after = (pathlib.Path(a) for a in sys.argv[1:])
    names = sorted({p.name for p in before.glob("*.ll")} | {p.name for p in after.glob("*.ll")})
    if not names:
        print("kernel_code_diff: no .ll files", file=sys.stderr)
        return 2
    status = 0
    identical = same_mix = total = 0
    largest = collections.Counter()
    keys = ("instructions", "vector", "memory", "branches", "stack slots", "calls")
    for name in names:
        a, b = before / name, after / name
        if not a.exists() or not b.exists():
            print(f"{name}: missing in {'before' if not a.exists() else 'after'}")
            status = 1
            continue
        options = (a.with_suffix(".options").read_text().strip()
                   if a.with_suffix(".options").exists() else "")
        ka, kb = kernels(a), kernels(b)
        for kernel in sorted(k for k in ka if k.startswith("mc_")):
            if kernel not in kb:
                print(f"{name} {kernel}: missing after")
                status = 1
                continue
            total += 1
            if ka[kernel]["text"] == kb[kernel]["text"]:
                identical += 1
                continue
            ma, mb = ka[kernel]["mix"], kb[kernel]["mix"]
            if all(ma[k] == mb[k] for k in keys):
                same_mix += 1
            moves = []
            for k in keys:
                if ma[k] != mb[k]:
                    moves.append(f"{k} {ma[k]} -> {mb[k]}")
                    change = abs(mb[k] - ma[k]) / max(ma[k], 1)
                    largest[k] = max(largest[k], change)
            print(f"{name} {kernel}: {'; '.join(moves) or 'same mix, other order'}  [{options}]")
    print(f"{total} kernels: {identical} identical, {same_mix} with the same mix in another "
          f"order, {total - identical - same_mix} with another mix")
    for k in keys:
        if largest[k]:
            print(f"  largest change of {k}: {100 * largest[k]:.2f} %")
    return status


if __name__ == "__main__":
    sys.exit(main())
