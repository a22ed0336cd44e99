#!/usr/bin/env python3
"""Screenshot of `vdbmarch view` for the README (docs/images/viewer.png): the CT head with the
ct preset, gradient shading, seen from the front, in headless chromium.

usage: /usr/bin/python3 scripts/viewer_screenshot.py VDBMARCH CT_HEAD.vdb OUT.png
(Debian's python3-selenium is installed for the system interpreter.)
"""
import subprocess
import sys
import tempfile
import time

from selenium import webdriver
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys
from selenium.webdriver.support.ui import Select


def idle(driver, frames):
    end = time.time() + 300
    while time.time() < end:
        state, shown = driver.execute_script(
            "const c = document.getElementById('view');"
            "return [c.dataset.state || '', Number(c.dataset.frames || 0)];")
        if state == "idle" and shown > frames:
            return shown
        time.sleep(0.1)
    sys.exit("timed out waiting for a frame")


def main():
    exe, vdb, out = sys.argv[1:4]
    saves = tempfile.TemporaryDirectory()  # so that the page shows Save enabled
    proc = subprocess.Popen([exe, "view", vdb, "--port", "0", "--quiet", "--save-dir", saves.name],
                            stdout=subprocess.PIPE, text=True)
    options = webdriver.ChromeOptions()
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1310,760",
              "--hide-scrollbars"):
        options.add_argument(a)
    driver = webdriver.Chrome(options=options)
    try:
        driver.get(proc.stdout.readline().split()[2])
        frames = idle(driver, 0)
        Select(driver.find_element(By.ID, "transfer")).select_by_visible_text("ct")
        Select(driver.find_element(By.ID, "filter")).select_by_visible_text("gradient")
        for field, value in (("tflo", "0"), ("tfhi", "1"), ("density", "0.5")):
            e = driver.find_element(By.ID, field)
            e.clear()
            e.send_keys(value + Keys.TAB)
        canvas = driver.find_element(By.ID, "view")
        canvas.send_keys(Keys.SHIFT + "y")  # from the front: -y, with z up
        canvas.send_keys(Keys.ARROW_LEFT)   # a quarter of the way to the side (15 degrees)
        frames = idle(driver, frames)
        time.sleep(0.5)
        frames = idle(driver, frames - 1)
        driver.execute_script("window.scrollTo(0, 0)")
        driver.save_screenshot(out)
    finally:
        driver.quit()
        proc.terminate()
        proc.wait(30)


if __name__ == "__main__":
    main()
