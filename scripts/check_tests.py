#!/usr/bin/env python3
"""What a green test run must have had, checked before and after ctest.

  check_tests.py preflight BUILD_DIR
      Fails with "no OpenCL device: ..." when vdbmarch finds no usable OpenCL device (the
      device chosen by $MC_TEST_DEVICE, if set), with "kernel build failed: ..." when the
      kernel does not build there, and with "shared real data missing: ..." when the shared
      data set ($MC_REAL_DATA_DIR, default ../shared/data/real next to the repository root) is
      not there.

  check_tests.py results JUNIT_XML [ALLOW_LIST]
      Reads ctest's --output-junit file and fails when a test did not run (skipped, disabled,
      not run) unless the allow-list (default tests/skip_allowlist.txt) names it with a reason,
      or when the file holds no test at all.

Exit status 0 when the check holds, 1 when it does not.
"""
import os
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def fail(message):
    print(f"check_tests: {message}", file=sys.stderr)
    return 1


def run(cmd, env=None):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    return p.returncode, p.stdout.strip()


def preflight(build_dir):
    exe = os.path.join(build_dir, "vdbmarch")
    if not os.access(exe, os.X_OK):
        return fail(f"{exe} is not built")
    code, out = run([exe, "info", "--devices"])
    if code != 0:
        return fail(f"no OpenCL device: `vdbmarch info --devices` exited {code}:\n{out}")
    print(out)
    # One tiny frame on the device the tests use: the device works and the kernel builds.
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [exe, "render", "--scene", "sphere", "--res", "8x8", "-q",
               "-o", os.path.join(tmp, "preflight.exr")]
        if os.environ.get("MC_TEST_DEVICE"):
            cmd += ["--device", os.environ["MC_TEST_DEVICE"]]
        env = dict(os.environ, VDBMARCH_TUNED_PATHS="")
        code, out = run(cmd, env)
    if code == 3:
        # Exit code 3 is either; the message tells them apart (device/program.cpp says
        # "OpenCL program build failed ..." or names the program's source that is missing).
        # vdbmarch's own error line first, then all it printed (the build log among it).
        said = next((line for line in out.splitlines() if line.startswith("vdbmarch ")), "")
        if "OpenCL program" in out or "MC_KERNEL_DIR" in out:
            return fail(f"kernel build failed: {said}\n{out}")
        return fail(f"no OpenCL device: {said}\n{out}")
    if code != 0:
        return fail(f"a render of the built-in sphere on the device exited {code}:\n{out}")
    data = os.environ.get("MC_REAL_DATA_DIR") or os.path.join(ROOT, "..", "shared", "data", "real")
    data = os.path.normpath(data)
    if not os.path.isdir(data) or not any(f.endswith(".vdb") for f in os.listdir(data)):
        return fail(f"shared real data missing: no .vdb files in {data} (the tests that read "
                    "real files need it; set MC_REAL_DATA_DIR to use another folder)")
    print(f"check_tests: preflight passed (a frame rendered, real data in {data})")
    return 0


def read_allow_list(path):
    """Test name -> reason, from lines 'TestSuite.TestName  reason' ('#' starts a comment)."""
    allowed = {}
    if not os.path.exists(path):
        return allowed, []
    errors = []
    with open(path, encoding="utf-8") as f:
        for number, line in enumerate(f, 1):
            line = line.split("#", 1)[0].strip()
            if not line:
                continue
            parts = line.split(None, 1)
            if len(parts) < 2:
                errors.append(f"{path}:{number}: '{parts[0]}' has no reason")
                continue
            allowed[parts[0]] = parts[1]
    return allowed, errors


def results(junit, allow_list):
    try:
        cases = ET.parse(junit).getroot().iter("testcase")
    except (OSError, ET.ParseError) as e:
        return fail(f"cannot read the test results {junit}: {e}")
    allowed, errors = read_allow_list(allow_list)
    if errors:
        return fail("bad allow-list:\n  " + "\n  ".join(errors))
    total, failed, not_run = 0, [], []
    for case in cases:
        total += 1
        name = case.get("name")
        status = case.get("status", "")
        out = case.findtext("system-out") or ""
        if status == "fail":
            failed.append(name)
        elif status != "run" or case.find("skipped") is not None or "[  SKIPPED ]" in out:
            why = (case.find("skipped").get("message", "") if case.find("skipped") is not None
                   else status)
            not_run.append((name, status, why))
    if total == 0:
        return fail(f"{junit} holds no test: nothing ran")
    refused = [t for t in not_run if t[0] not in allowed]
    allowed_skips = [t for t in not_run if t[0] in allowed]
    shown = os.path.relpath(allow_list, ROOT)
    if shown.startswith(".."):
        shown = allow_list
    print(f"check_tests: {total} tests, {len(failed)} failed, {len(not_run)} did not run "
          f"({len(allowed_skips)} allowed by {shown})")
    for name, _, _ in allowed_skips:
        print(f"  allowed skip: {name}: {allowed[name]}")
    stale = sorted(set(allowed) - {t[0] for t in not_run})
    for name in stale:
        print(f"  note: {name} is allowed to skip but ran (or was not selected)")
    if refused:
        lines = [f"{name} ({status}: {why})" for name, status, why in refused]
        return fail("tests did not run and are not in the allow-list (a skip is a failure):\n  "
                    + "\n  ".join(lines))
    return 1 if failed else 0


def main(argv):
    if len(argv) == 3 and argv[1] == "preflight":
        return preflight(argv[2])
    if len(argv) in (3, 4) and argv[1] == "results":
        allow_list = argv[3] if len(argv) == 4 else os.path.join(ROOT, "tests",
                                                                 "skip_allowlist.txt")
        return results(argv[2], allow_list)
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
