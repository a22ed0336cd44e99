#!/usr/bin/env python3
"""`vdbmarch view` in a real browser: headless chromium driven by selenium.

The page loads without console errors, the first image arrives, a drag changes the camera and
the image (through reduced frames), a new transfer range changes the image, Save writes files
that the shown `vdbmarch render` command reproduces byte for byte (EXR and PNG) without
touching an existing file, bad requests get 400 with a message, a second browser and concurrent
clients do not break the first, a non-loopback bind needs a token that every request must
carry, and SIGINT/SIGTERM stop the server with exit code 0.

A missing chromium, chromedriver or selenium is a failure, never a skip.

usage: viewer_browser_test.py --vdbmarch EXE --source-dir DIR [--file VDB] [--screenshot PNG]
"""
import argparse
import hashlib
import json
import os
import shlex
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import urllib.error
import urllib.request

TIMEOUT = 120  # seconds for any one wait: a loaded CI machine renders slowly


def fail(message):
    print("FAIL: " + message, flush=True)
    sys.exit(1)


try:
    from selenium import webdriver
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.actions.wheel_input import ScrollOrigin
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys
    from selenium.webdriver.support.ui import Select
except ImportError as e:
    fail("python3-selenium is missing (scripts/setup.sh installs it): %s" % e)


def wait_until(what, condition, timeout=TIMEOUT):
    end = time.time() + timeout
    while time.time() < end:
        value = condition()
        if value:
            return value
        time.sleep(0.05)
    fail("timed out waiting until " + what)


class Server:
    """A `vdbmarch view` process and the address it printed."""

    def __init__(self, exe, args):
        self.proc = subprocess.Popen([exe, "view"] + args, stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, text=True)
        self.stderr = []
        threading.Thread(target=lambda: self.stderr.extend(self.proc.stderr), daemon=True).start()
        line = []
        reader = threading.Thread(target=lambda: line.append(self.proc.stdout.readline()),
                                  daemon=True)
        reader.start()
        reader.join(TIMEOUT)
        if not line or "http://" not in line[0]:
            self.proc.kill()
            fail("vdbmarch view printed no address: %r, stderr: %s" % (line, "".join(self.stderr)))
        self.url = line[0].split()[2]  # "vdbmarch view: http://HOST:PORT/[?token=T] ..."
        self.base = self.url.split("?")[0]

    def stop(self, sig):
        self.proc.send_signal(sig)
        try:
            rc = self.proc.wait(30)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            fail("vdbmarch view did not stop within 30 s of signal %d" % sig)
        if rc != 0:
            fail("vdbmarch view exited with %d after signal %d: %s" %
                 (rc, sig, "".join(self.stderr)))


def http(url, method="GET", headers=None):
    """(status, body) of a request; an HTTP error status is a result, not an exception."""
    req = urllib.request.Request(url, method=method, headers=headers or {},
                                 data=b"" if method == "POST" else None)
    try:
        with urllib.request.urlopen(req, timeout=TIMEOUT) as r:
            return r.status, r.read()
    except urllib.error.HTTPError as e:
        return e.code, e.read()


def browser(chromium, driver_exe):
    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    for a in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--disable-gpu",
              "--window-size=1400,900", "--no-first-run"):
        options.add_argument(a)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    service = webdriver.chrome.service.Service(executable_path=driver_exe)
    return webdriver.Chrome(service=service, options=options)


def canvas_state(driver):
    return driver.execute_script(
        "const c = document.getElementById('view');"
        "return [c.dataset.state || '', Number(c.dataset.frames || 0), c.dataset.camera || '',"
        "        Number(c.dataset.previews || 0)];")


def image_hash(driver):
    url = driver.execute_script("return document.getElementById('view').toDataURL()")
    return hashlib.sha256(url.encode()).hexdigest()


def wait_frame(driver, frames_before, what):
    """Waits until a newer full frame is shown and nothing is pending."""
    return wait_until(what, lambda: (lambda s: s if s[0] == "idle" and s[1] > frames_before
                                     else None)(canvas_state(driver)))


def no_console_errors(driver, who):
    errors = [e for e in driver.get_log("browser") if e.get("level") == "SEVERE"]
    if errors:
        fail("%s: console errors: %s" % (who, errors))


def page_error(driver):
    return driver.execute_script(
        "const e = document.getElementById('error'); return e.hidden ? '' : e.textContent;")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--vdbmarch", required=True)
    ap.add_argument("--source-dir", required=True)
    ap.add_argument("--file", default="mri_head_unc_brainsmall.vdb",
                    help="a file of the shared real data")
    ap.add_argument("--screenshot", help="also write a screenshot of the page here")
    args = ap.parse_args()

    data = os.environ.get("MC_REAL_DATA_DIR") or os.path.join(args.source_dir, "..", "shared",
                                                               "data", "real")
    vdb = args.file if os.path.isabs(args.file) else os.path.join(data, args.file)
    if not os.path.isfile(vdb):
        fail("shared real data missing: %s (../shared/data/real/ beside the repository root, "
             "or $MC_REAL_DATA_DIR)" % vdb)
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    driver_exe = shutil.which("chromedriver")
    if not chromium or not driver_exe:
        fail("chromium and chromedriver are needed (Debian packages chromium, chromium-driver; "
             "scripts/setup.sh installs them)")

    work = tempfile.mkdtemp(prefix="vdbmarch-view-test-")
    save_dir = os.path.join(work, "saved")
    os.mkdir(save_dir)
    # A file the viewer must not replace: Save takes the next free name.
    keep = os.path.join(save_dir, "view_0001.png")
    with open(keep, "wb") as f:
        f.write(b"not an image of the viewer")

    tf_file = os.path.join(args.source_dir, "samples", "tf_isoband.txt")
    server = Server(args.vdbmarch, [vdb, "--port", "0", "--save-dir", save_dir,
                                    "--transfer-file", tf_file])
    drivers = []
    try:
        d1 = browser(chromium, driver_exe)
        drivers.append(d1)
        d1.get(server.url)

        # The first image (the default 960x540), then a smaller image for speed.
        state = wait_until("the first image arrives", lambda: canvas_state(d1)[1] >= 1 or None)
        if page_error(d1):
            fail("the page shows an error: " + page_error(d1))
        Select(d1.find_element(By.ID, "res")).select_by_visible_text("320x180")
        state = wait_frame(d1, canvas_state(d1)[1], "the 320x180 image arrives")
        width = d1.execute_script("return document.getElementById('view').width")
        if width != 320:
            fail("the canvas is %d pixels wide after choosing 320x180" % width)

        # A drag orbits the camera: reduced frames while it moves, then the full one.
        camera0, image0, previews0 = state[2], image_hash(d1), state[3]
        canvas = d1.find_element(By.ID, "view")
        ActionChains(d1).move_to_element(canvas).click_and_hold().move_by_offset(30, 0) \
            .pause(0.2).move_by_offset(30, 10).pause(0.2).move_by_offset(20, 5).release() \
            .perform()
        state = wait_frame(d1, state[1], "the image after a drag arrives")
        if state[2] == camera0:
            fail("a drag did not move the camera: %s" % camera0)
        if image_hash(d1) == image0:
            fail("a drag did not change the image")
        if state[3] <= previews0:
            fail("no reduced frame was shown during the drag")

        # Shift-drag pans, the wheel zooms, R resets: each changes the camera.
        for name, act in (
                ("a shift-drag", lambda: ActionChains(d1).key_down(Keys.SHIFT)
                 .move_to_element(canvas).click_and_hold().move_by_offset(25, 15).release()
                 .key_up(Keys.SHIFT).perform()),
                ("the wheel", lambda: ActionChains(d1).scroll_from_origin(
                    ScrollOrigin.from_element(canvas), 0, 200).perform()),
                ("the key X", lambda: canvas.send_keys("x")),
                ("the key W", lambda: canvas.send_keys("w")),
                ("the key R", lambda: canvas.send_keys("r"))):
            before = canvas_state(d1)
            act()
            state = wait_until(name + " moves the camera", lambda: (
                lambda s: s if s[0] == "idle" and s[1] > before[1] and s[2] != before[2]
                else None)(canvas_state(d1)))
        if state[2] != camera0:
            fail("R did not restore the first camera: %s, not %s" % (state[2], camera0))

        # A new transfer range changes the image.
        image1 = image_hash(d1)
        for field, value in (("tflo", "0.35"), ("tfhi", "0.8")):
            e = d1.find_element(By.ID, field)
            e.clear()
            e.send_keys(value + Keys.TAB)
        state = wait_frame(d1, state[1], "the image with the new transfer range arrives")
        wait_until("the range's second field is rendered", lambda: (
            lambda s: s[0] == "idle")(canvas_state(d1)))
        if image_hash(d1) == image1:
            fail("changing the transfer range did not change the image")
        if page_error(d1):
            fail("the page shows an error: " + page_error(d1))

        # A second browser gets its own images while the first keeps working.
        d2 = browser(chromium, driver_exe)
        drivers.append(d2)
        d2.get(server.url)
        wait_until("the second client's first image arrives",
                   lambda: canvas_state(d2)[1] >= 1 or None)
        before = canvas_state(d1)
        canvas.send_keys(Keys.ARROW_LEFT)
        wait_until("the first client's next image arrives while a second one is open", lambda: (
            lambda s: s[0] == "idle" and s[1] > before[1] and s[2] != before[2])(
                canvas_state(d1)))

        # Concurrent clients, each request served one frame at a time: every answer is an
        # image (200) or, for a request replaced by a newer one of its client, 204.
        statuses = []

        def hammer(i):
            for k in range(3):
                statuses.append(http(server.base + "render?res=64x36&client=h%d&div=%d" %
                                     (i, 1 + k % 2))[0])

        threads = [threading.Thread(target=hammer, args=(i,)) for i in range(6)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        if any(s not in (200, 204) for s in statuses) or statuses.count(200) < 6:
            fail("concurrent requests answered %s" % statuses)

        # Bad requests: 400 with a message naming what is wrong; the server lives on.
        for query, word in (("render?res=abc", "res"), ("render?res=10x10", "res"),
                            ("render?fov=500", "fov"), ("render?step=0", "step"),
                            ("render?eye=1,2,3", "lookat"), ("render?filter=nope", "filter"),
                            ("render?transfer=/etc/passwd", "transfer"),
                            ("render?tfrange=1,0", "tfrange"), ("render?density=nan", "density"),
                            ("render?nosuch=1", "nosuch"), ("render?div=3.5", "div"),
                            ("render?grid=missing", "grid"), ("info?grid=missing", "grid"),
                            ("render?res=64x36&res=96x54", "res"),
                            ("render?eye=0,10,0&lookat=0,0,0", "up")):
            status, body = http(server.base + query)
            if status != 400 or word not in body.decode():
                fail("%s answered %d %r, not 400 naming '%s'" % (query, status, body, word))
        with socket.create_connection(("127.0.0.1", int(server.base.split(":")[2][:-1])),
                                      timeout=TIMEOUT) as s:
            s.sendall(b"NOT HTTP AT ALL\r\n\r\n")
            reply = s.recv(100)
            if not reply.startswith(b"HTTP/1.1 400"):
                fail("a malformed request line got %r" % reply)
        if http(server.base + "nosuch")[0] != 404:
            fail("an unknown path did not get 404")
        status, _ = http(server.base + "info", headers={"Host": "example.com"})
        if status != 403:
            fail("a request for a non-loopback host name got %d, not 403" % status)

        # Save: view_0002 (view_0001.png exists), and the command reproduces both files, with
        # a transfer file of the command line and another filter chosen on the page.
        wait_until("the first client is idle", lambda: canvas_state(d1)[0] == "idle")
        for control, value in (("transfer", "tf_isoband.txt"), ("filter", "catmull-rom")):
            before = canvas_state(d1)
            Select(d1.find_element(By.ID, control)).select_by_visible_text(value)
            wait_frame(d1, before[1], "the image with %s %s arrives" % (control, value))
        d1.find_element(By.ID, "save").click()
        command = wait_until("Save shows the command",
                             lambda: d1.find_element(By.ID, "command").text.strip() or None)
        if page_error(d1):
            fail("Save shows an error: " + page_error(d1))
        exr = os.path.join(save_dir, "view_0002.exr")
        png = os.path.join(save_dir, "view_0002.png")
        for f in (exr, png):
            if not os.path.isfile(f):
                fail("Save did not write %s (folder: %s)" % (f, os.listdir(save_dir)))
        with open(keep, "rb") as f:
            if f.read() != b"not an image of the viewer":
                fail("Save replaced an existing file")
        words = shlex.split(command)
        if words[:2] != ["vdbmarch", "render"] or "-o" not in words:
            fail("not a render command: " + command)
        for option, value in (("--transfer", os.path.abspath(tf_file)),
                              ("--filter", "catmull-rom"), ("--tf-range", "0.35,0.8")):
            if option not in words or words[words.index(option) + 1] != value:
                fail("the command does not hold %s %s: %s" % (option, value, command))
        if words[words.index("-o") + 1] != exr:
            fail("the command writes %s, not the saved %s" % (words[words.index("-o") + 1], exr))
        for saved in (exr, png):
            again = os.path.join(work, "again" + os.path.splitext(saved)[1])
            words[0] = args.vdbmarch
            words[words.index("-o") + 1] = again
            r = subprocess.run(words + ["--quiet"], capture_output=True, text=True)
            if r.returncode != 0:
                fail("the saved command failed (%d): %s" % (r.returncode, r.stderr))
            with open(saved, "rb") as a, open(again, "rb") as b:
                if a.read() != b.read():
                    fail("the saved command does not reproduce %s byte for byte" % saved)
        if args.screenshot:
            d1.save_screenshot(args.screenshot)
        no_console_errors(d1, "first client")
        no_console_errors(d2, "second client")
    finally:
        for d in drivers:
            d.quit()
        if server.proc.poll() is None:
            server.stop(signal.SIGINT)

    # Reachable from other machines only with a token, checked on every request.
    r = subprocess.run([args.vdbmarch, "view", vdb, "--bind", "0.0.0.0", "--port", "0"],
                       capture_output=True, text=True, timeout=TIMEOUT)
    if r.returncode != 2 or "--token" not in r.stderr:
        fail("--bind 0.0.0.0 without --token gave %d: %s" % (r.returncode, r.stderr))
    guarded = Server(args.vdbmarch, [vdb, "--bind", "0.0.0.0", "--port", "0", "--token",
                                     "s3cret-token"])
    try:
        port = guarded.base.split(":")[2].rstrip("/")
        local = "http://127.0.0.1:%s/" % port
        for path in ("", "info", "render?res=64x36", "viewer.js"):
            status, _ = http(local + path)
            if status != 403:
                fail("/%s without the token got %d, not 403" % (path, status))
        if http(local + "info?token=wrong")[0] != 403:
            fail("a wrong token was accepted")
        if http(local + "info?token=s3cret-token")[0] != 200:
            fail("the token in the query was refused")
        if http(local + "render?res=64x36", headers={"X-Vdbmarch-Token": "s3cret-token"})[0] != 200:
            fail("the token in the header was refused")
        if http(local + "viewer.js", headers={"Cookie": "a=1; vdbmarch_token=wrong"})[0] != 403:
            fail("a wrong token in the cookie was accepted")
        # The page opened with the token works: what it loads carries the cookie it set.
        d3 = browser(chromium, driver_exe)
        try:
            d3.get(local + "?token=s3cret-token")
            wait_until("the first image with a token arrives",
                       lambda: canvas_state(d3)[1] >= 1 or None)
            no_console_errors(d3, "client with a token")
        finally:
            d3.quit()
    finally:
        guarded.stop(signal.SIGTERM)
    # A device pool smaller than the volume: the bricks stream through it frame after frame,
    # and the image is still the one the command renders with the whole pool.
    small_dir = os.path.join(work, "small")
    os.mkdir(small_dir)
    small = Server(args.vdbmarch, [vdb, "--port", "0", "--device-memory", "6M", "--save-dir",
                                   small_dir])
    try:
        view = "res=320x180&eye=150,40,200&lookat=0,0,0&filter=catmull-rom&transfer=heat"
        for k in range(2):
            req = urllib.request.Request(small.base + "render?" + view)
            with urllib.request.urlopen(req, timeout=TIMEOUT) as r:
                stats = json.loads(r.headers["X-Vdbmarch-Stats"])
            if not stats["bricksRendered"] > stats["poolSlots"] or stats["bricksUploaded"] == 0:
                fail("frame %d with --device-memory 6M did not stream its bricks: %s" % (k, stats))
        status, body = http(small.base + "save?" + view, method="POST")
        if status != 200:
            fail("Save with --device-memory 6M: %d %r" % (status, body))
        saved = json.loads(body)
        words = shlex.split(saved["command"])
        words[0] = args.vdbmarch
        again = os.path.join(work, "small_again.exr")
        words[words.index("-o") + 1] = again
        r = subprocess.run(words + ["--quiet"], capture_output=True, text=True)
        with open(saved["exr"], "rb") as a, open(again, "rb") as b:
            if r.returncode != 0 or a.read() != b.read():
                fail("with --device-memory 6M the saved command does not reproduce the image: "
                     "%s" % r.stderr)
    finally:
        small.stop(signal.SIGTERM)
    shutil.rmtree(work)
    print("viewer browser test passed")


if __name__ == "__main__":
    main()
