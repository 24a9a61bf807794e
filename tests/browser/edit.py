"""The point editor in a real browser: headless Chromium driven through chromedriver (selenium).

python3 tests/browser/edit.py WARPMORPH_BINARY WORK_DIR

Starts `warpmorph edit` on the samples (point files copied into WORK_DIR), loads the page, adds a
pair by clicking on A then on B, drags a point, moves the t slider, saves with Ctrl+S, and checks
the point files on disk; leaves WORK_DIR/editor.png (a screenshot). Exits non-zero on failure.
"""
import os
import shutil
import subprocess
import sys
import time

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.actions.action_builder import ActionBuilder
from selenium.webdriver.common.keys import Keys

binary, work = sys.argv[1], sys.argv[2]
root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
samples = os.path.join(root, "samples")
pa, pb = os.path.join(work, "astronaut.txt"), os.path.join(work, "cat.txt")
shutil.copy(os.path.join(samples, "astronaut.txt"), pa)
shutil.copy(os.path.join(samples, "cat.txt"), pb)

def launch(files):
    p = subprocess.Popen(
        [binary, "edit", os.path.join(samples, "astronaut.png"), os.path.join(samples, "cat.png"),
         "--idle", "120s"] + files,
        stdout=subprocess.PIPE, text=True)
    p.url = p.stdout.readline().strip().split(": ", 1)[1]
    return p


server = launch(["--points-a", pa, "--points-b", pb])
url = server.url


def points(path):
    out = []
    for line in open(path):
        body = line.split("#")[0].strip()
        if body:
            out.append(tuple(float(v) for v in body.replace(",", " ").split()))
    return out


def wait(cond, what, timeout=10.0):
    end = time.time() + timeout
    while time.time() < end:
        v = cond()
        if v:
            return v
        time.sleep(0.05)
    raise AssertionError("timed out waiting for " + what)


opts = webdriver.ChromeOptions()
for a in ["--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=2000,1100",
          "--disable-dev-shm-usage", "--force-device-scale-factor=1"]:
    opts.add_argument(a)
driver = webdriver.Chrome(service=Service(shutil.which("chromedriver")), options=opts)
try:
    def ready():
        wait(lambda: driver.execute_script(
            "return document.body.dataset.ready === '1' && wm.S.mesh !== null && wm.view.zoom > 1"),
            "the page, its images and the mesh")

    driver.get(url)
    ready()
    assert driver.execute_script("return wm.S.pairs.length") == 43
    assert driver.execute_script("return wm.S.mesh.triangles.length") > 80
    assert driver.execute_script("return wm.S.mesh.folds.length") == 0

    def at(side, x, y):
        cx, cy = driver.execute_script("return wm.clientOf(arguments[0], arguments[1], arguments[2])", side, x, y)
        return int(round(cx)), int(round(cy))

    def click(side, x, y):
        ab = ActionBuilder(driver)
        ab.pointer_action.move_to_location(*at(side, x, y)).click()
        ab.perform()

    # A pair: a click on A, then on B.
    click("a", 300, 400)
    assert driver.execute_script("return wm.S.pending !== null")
    click("b", 310, 395)
    last = driver.execute_script("return wm.S.pairs[wm.S.pairs.length - 1]")
    assert last["a"] == [300, 400] and last["b"] == [310, 395], last
    def drag(side, p, q):
        ab = ActionBuilder(driver)
        ab.pointer_action.move_to_location(*at(side, p[0], p[1])).pointer_down()
        for k in range(1, 6):
            ab.pointer_action.move_to_location(
                *at(side, p[0] + (q[0] - p[0]) * k / 5, p[1] + (q[1] - p[1]) * k / 5))
        ab.pointer_action.pointer_up()
        ab.perform()

    # A drag: point 1 on A from (193, 100) to (196, 104).
    drag("a", [193, 100], [196, 104])
    first = driver.execute_script("return wm.S.pairs[0]")
    assert first["a"] == [196, 104], first
    # Undo and redo the drag.
    ActionChains(driver).key_down(Keys.CONTROL).send_keys("z").key_up(Keys.CONTROL).perform()
    assert driver.execute_script("return wm.S.pairs[0].a") == [193, 100]
    ActionChains(driver).key_down(Keys.CONTROL).key_down(Keys.SHIFT).send_keys("z").key_up(Keys.SHIFT).key_up(Keys.CONTROL).perform()
    assert driver.execute_script("return wm.S.pairs[0].a") == [196, 104]
    # The slider: the preview follows.
    start = time.time()
    driver.execute_script("const t = document.getElementById('t'); t.value = 0.8; t.dispatchEvent(new Event('input'));")
    wait(lambda: driver.execute_script("return document.getElementById('preview').dataset.t === '0.8' && document.getElementById('preview').complete"), "the preview at t = 0.8")
    print("preview at t = 0.8 shown %.0f ms after the slider moved" % (1000 * (time.time() - start)))
    assert driver.execute_script("return wm.S.dirty") is True
    # Save with Ctrl+S.
    ActionChains(driver).key_down(Keys.CONTROL).send_keys("s").key_up(Keys.CONTROL).perform()
    wait(lambda: driver.find_element("id", "status").text == "saved", "the save")
    a, b = points(pa), points(pb)
    assert len(a) == 44 and len(b) == 44, (len(a), len(b))
    assert a[0] == (196, 104), a[0]
    assert a[-1] == (300, 400) and b[-1] == (310, 395), (a[-1], b[-1])
    driver.save_screenshot(os.path.join(work, "editor.png"))
    server.terminate()

    # Feature lines: a new line is two clicks on A (its ends), two on B.
    la, lb = os.path.join(work, "astronaut.lines"), os.path.join(work, "cat.lines")
    shutil.copy(os.path.join(samples, "astronaut.lines"), la)
    shutil.copy(os.path.join(samples, "cat.lines"), lb)
    server = launch(["--lines-a", la, "--lines-b", lb])
    driver.get(server.url)
    ready()
    assert driver.execute_script("return wm.S.kind") == "lines"
    n = driver.execute_script("return wm.S.pairs.length")
    for side, x, y in [("a", 100, 400), ("a", 160, 420), ("b", 110, 410), ("b", 170, 430)]:
        click(side, x, y)
    assert driver.execute_script("return wm.S.pairs.length") == n + 2
    ActionChains(driver).key_down(Keys.CONTROL).send_keys("s").key_up(Keys.CONTROL).perform()
    wait(lambda: driver.find_element("id", "status").text == "saved", "the lines' save")
    last = [l for l in open(lb) if l.split("#")[0].strip()][-1].split()
    assert [float(v) for v in last] == [110, 410, 170, 430], last
    server.terminate()

    # Control grids: a node is dragged, none added.
    ga, gb = os.path.join(work, "astronaut-grid.txt"), os.path.join(work, "cat-grid.txt")
    shutil.copy(os.path.join(samples, "astronaut-grid.txt"), ga)
    shutil.copy(os.path.join(samples, "cat-grid.txt"), gb)
    server = launch(["--grid-a", ga, "--grid-b", gb])
    driver.get(server.url)
    ready()
    assert driver.execute_script("return wm.S.kind") == "grid"
    node = driver.execute_script("return wm.S.pairs[40].a")
    target = [round(node[0]) + 6, round(node[1]) - 5]
    drag("a", node, target)
    click("a", 20, 20)
    assert driver.execute_script("return wm.S.pairs.length") == 81
    ActionChains(driver).key_down(Keys.CONTROL).send_keys("s").key_up(Keys.CONTROL).perform()
    wait(lambda: driver.find_element("id", "status").text == "saved", "the grid's save")
    rows = [l for l in open(ga) if l.split("#")[0].strip()]
    assert [float(v) for v in rows[1 + 40].split("#")[0].split()] == target, rows[41]
    print("ok")
finally:
    driver.quit()
    server.terminate()
