#!/usr/bin/env python3
"""The C++ sources of a build's compile database, split by whether they include OpenVDB.

  tidy_scope.py BUILD_DIR without-openvdb|with-openvdb|all

Prints, one a line and relative to the repository root, the sources that git tracks and that
BUILD_DIR/compile_commands.json compiles (generated sources are left out: they are not ours to
tidy), those whose object includes no OpenVDB header, those that do, or all of them. Which
headers an object includes is read from ninja's record of the last build (ninja -t deps), so
the build must have run: a source with no record is an error, never left out unseen.
clang-tidy parses every OpenVDB header again for each source that includes one, and runs its
checks over them (14 to 18 CPU seconds a source, against 2 to 13 without: README, CI's time).

Exit status 0, or 2 when the database or the record cannot be read.
"""
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def fail(message):
    print(f"tidy_scope: {message}", file=sys.stderr)
    return 2


def deps_of(build_dir):
    """Object (relative to BUILD_DIR) -> the files ninja recorded it read."""
    p = subprocess.run(["ninja", "-C", build_dir, "-t", "deps"], stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"ninja -t deps in {build_dir} exited {p.returncode}: {p.stderr}")
    deps, current = {}, None
    for line in p.stdout.splitlines():
        if line and not line[0].isspace():
            current = line.split(":", 1)[0]
            # "#deps 0, deps mtime 0 (STALE)": the object changed since, or is not built.
            deps[current] = None if "(STALE)" in line else []
        elif line.strip() and current is not None and deps[current] is not None:
            deps[current].append(line.strip())
    return deps


def main(argv):
    if len(argv) != 3 or argv[2] not in ("without-openvdb", "with-openvdb", "all"):
        print(__doc__, file=sys.stderr)
        return 2
    build_dir, which = argv[1], argv[2]
    db = os.path.join(build_dir, "compile_commands.json")
    try:
        with open(db, encoding="utf-8") as f:
            entries = json.load(f)
        deps = deps_of(build_dir)
        tracked = set(subprocess.run(["git", "-C", ROOT, "ls-files", "*.cpp"], check=True,
                                     stdout=subprocess.PIPE, text=True).stdout.split())
    except (OSError, ValueError, RuntimeError, subprocess.CalledProcessError) as e:
        return fail(f"cannot read {db} or the build's record: {e} (run scripts/build.sh)")
    with_vdb, without_vdb, errors = set(), set(), []
    for entry in entries:
        source = os.path.relpath(os.path.join(entry["directory"], entry["file"]), ROOT)
        if source not in tracked:
            continue
        output = entry.get("output")
        if output is None:
            words = entry.get("command", "").split()
            output = words[words.index("-o") + 1] if "-o" in words else None
        record = deps.get(output) if output else None
        if record is None:
            errors.append(f"{source}: no record of what {output} includes in {build_dir}")
            continue
        (with_vdb if any("/openvdb/" in h for h in record) else without_vdb).add(source)
    if errors:
        return fail("the build has not run on these (run scripts/build.sh):\n  " +
                    "\n  ".join(errors))
    # A source compiled twice (cli/options.cpp: vdbmarch and the fuzz driver) is one source.
    without_vdb -= with_vdb
    chosen = {"with-openvdb": with_vdb, "without-openvdb": without_vdb,
              "all": with_vdb | without_vdb}[which]
    print("\n".join(sorted(chosen)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
