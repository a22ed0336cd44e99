#!/usr/bin/env python3
"""The build targets that the tests a ctest selection runs need, read from ctest itself.

  test_targets.py targets BUILD_DIR [CTEST_ARGS...]
      Prints, one a line, the ninja targets to build for the tests that CTEST_ARGS selects by
      label (-L/--label-regex, -LE/--label-exclude; ctest's own matching), always with
      vdbmarch (check_tests.py preflight runs it). Before an executable is built, ctest lists
      its tests as one placeholder, <name>_NOT_BUILT, labelled like the executable
      (tests/CMakeLists.txt, mc_label_placeholder): it stands for target <name>. A built one's
      tests name their executable, and any build output among their arguments (viewer_browser
      runs vdbmarch) is a target too. Prints "all" when CTEST_ARGS selects by no label: tests
      are named only once their executables are built, so a selection by name (-R, -E, -I)
      cannot tell which executables it needs.

  test_targets.py check BUILD_DIR [CTEST_ARGS...]
      After the build: fails, naming them, when a test that CTEST_ARGS selects is still a
      placeholder (its executable was not built, so its tests would not run).

Exit status 0 when it holds, 1 when it does not, 2 when ctest's listing cannot be read.
"""
import json
import os
import subprocess
import sys

PLACEHOLDER = "_NOT_BUILT"
# ctest's options that take a value and select by label, and those that select otherwise.
LABEL_OPTIONS = {"-L", "--label-regex", "-LE", "--label-exclude"}


def fail(message, code=1):
    print(f"test_targets: {message}", file=sys.stderr)
    return code


def listing(build_dir, args):
    cmd = ["ctest", "--test-dir", build_dir, "-N", "--show-only=json-v1", *args]
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"`{' '.join(cmd)}` exited {p.returncode}:\n{p.stderr}")
    return json.loads(p.stdout).get("tests", [])


def label_args(args):
    """The label options of ctest's arguments, or None when they select by no label."""
    picked, i = [], 0
    while i < len(args):
        a = args[i]
        if a in LABEL_OPTIONS and i + 1 < len(args):
            picked += [a, args[i + 1]]
            i += 2
            continue
        if a.startswith("-L") or a.startswith("--label-"):
            # A form not read here (-L=..., --label-regex=...): build everything rather
            # than guess.
            return None
        i += 1
    return picked or None


def ninja_outputs(build_dir):
    p = subprocess.run(["ninja", "-C", build_dir, "-t", "targets", "all"],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"ninja -t targets all in {build_dir} exited {p.returncode}:\n"
                           f"{p.stderr}")
    return {line.split(":", 1)[0] for line in p.stdout.splitlines() if ":" in line}


def is_placeholder(test):
    # ctest finds no executable named like the placeholder, so it lists it with no command.
    command = test.get("command") or []
    name = test.get("name", "")
    return name.endswith(PLACEHOLDER) and (not command or os.path.basename(command[0]) == name)


def targets(build_dir, args):
    labels = label_args(args)
    if labels is None:
        return ["all"]
    tests = listing(build_dir, labels)
    if not tests:
        raise RuntimeError(f"ctest {' '.join(labels)} selects no test in {build_dir}")
    outputs = ninja_outputs(build_dir)
    root = os.path.realpath(build_dir)
    found = {"vdbmarch"}
    for test in tests:
        if is_placeholder(test):
            found.add(test["name"][: -len(PLACEHOLDER)])
            continue
        for word in test.get("command") or []:
            if not os.path.isabs(word):
                continue
            rel = os.path.relpath(os.path.realpath(word), root)
            if not rel.startswith("..") and rel in outputs:
                found.add(rel)
    missing = sorted(t for t in found if t not in outputs)
    if missing:
        raise RuntimeError(f"not targets of {build_dir}: {' '.join(missing)}")
    return sorted(found)


def check(build_dir, args):
    left = [t["name"] for t in listing(build_dir, args) if is_placeholder(t)]
    if left:
        return fail(f"{len(left)} test executable(s) selected but not built, their tests "
                    f"would not run: {' '.join(n[: -len(PLACEHOLDER)] for n in left)}")
    return 0


def main(argv):
    if len(argv) < 3 or argv[1] not in ("targets", "check"):
        print(__doc__, file=sys.stderr)
        return 2
    build_dir, args = argv[2], argv[3:]
    try:
        if argv[1] == "targets":
            print("\n".join(targets(build_dir, args)))
            return 0
        return check(build_dir, args)
    except (RuntimeError, ValueError, OSError) as e:
        return fail(str(e), 2)


if __name__ == "__main__":
    sys.exit(main(sys.argv))
