#!/usr/bin/env python3
"""The pages in a real browser: headless Chromium (WebDriver, python3-selenium) against the real
server on a loopback port with a real SQLite database, started with --token.

Opens /, gives the token once, submits a small preset D job with the form (first with a normal
stress the spec refuses, whose 422 must show at that field), follows the job to succeeded on its
page, checks that the stress-ratio plot's path is the job's own curve (its points mapped back
through the plot area's axes equal the curves the API serves), that the strain-field, column and
rose plots are there, and that a hostile label is shown as text. Then submits a series of three
normal stresses with the same form, follows its page to succeeded and checks that the envelope
plot's markers are the envelope's points. Saves screenshots of the form, job, history, series
and series-list pages in SHOTS_DIR (under the build folder).

Usage: browser_test.py SHEARBOX_BINARY SHOTS_DIR
Exit status 0 passed, 1 failed, 77 skipped (no Chromium, chromedriver or selenium installed).
"""
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

try:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support import expected_conditions as ec
    from selenium.webdriver.support.ui import WebDriverWait
except ImportError:
    print("SKIP: python3-selenium is not installed (scripts/install-deps)")
    sys.exit(77)

TOKEN = "pages-test-token"
HOSTILE = '<script>window.__pwned = 1</script><img src=x onerror="window.__pwned = 2">'
# Small and quick: about 350 disks, 3 mm of shearing (2-3 s of engine time in Release, long
# enough for the page to show it running).
BOX = {"box_length": "16", "box_height": "11", "max_displacement": "3", "seed": "3"}


def find_tool(*names):
    for n in names:
        path = shutil.which(n) or (n if os.path.exists(n) else None)
        if path:
            return path
    return None


def start_server(binary, tmp):
    log = open(os.path.join(tmp, "server.log"), "w")
    proc = subprocess.Popen([binary, "serve", "--host", "127.0.0.1", "--port", "0",
                             "--workers", "1", "--db", os.path.join(tmp, "jobs.db"),
                             "--token", TOKEN], stdout=log, stderr=subprocess.STDOUT)
    deadline = time.time() + 30
    while time.time() < deadline:
        with open(os.path.join(tmp, "server.log")) as f:
            m = re.search(r"listening host=127\.0\.0\.1 port=(\d+)", f.read())
        if m:
            return proc, int(m.group(1))
        if proc.poll() is not None:
            break
        time.sleep(0.1)
    proc.kill()
    raise RuntimeError("the server did not start; its log:\n" +
                       open(os.path.join(tmp, "server.log")).read())


def check(cond, what):
    if not cond:
        raise AssertionError(what)
    print("ok:", what)


def full_page_screenshot(driver, path):
    # The window's height includes the browser's own frame (outer minus inner height): add it, or
    # the page's foot is cut off.
    height, frame = driver.execute_script(
        "return [document.documentElement.scrollHeight, window.outerHeight - window.innerHeight]")
    driver.set_window_size(1200, min(max(height + frame + 20, 700), 6000))
    time.sleep(0.3)
    driver.save_screenshot(path)
    driver.set_window_size(1200, 900)
    print("screenshot:", path)


def give_token(driver, wait):
    wait.until(ec.visibility_of_element_located((By.ID, "token-input")))
    driver.find_element(By.ID, "token-input").send_keys(TOKEN)
    driver.find_element(By.CSS_SELECTOR, "#token-form button").click()


def fetch_json(driver, path):
    """GET path from the page, with the token the page keeps (the page's own way)."""
    return driver.execute_async_script(
        "const done = arguments[arguments.length - 1];"
        "fetch(arguments[0], {headers: {Authorization: 'Bearer ' +"
        " sessionStorage.getItem('shearbox-token')}}).then(r => r.json()).then(done);", path)


def check_curve_path(driver, job_id):
    """The stress-ratio plot's boundary path against the job's curves, point by point."""
    svg = driver.find_element(By.CSS_SELECTOR, 'figure[data-plot="stress_ratio"] svg')
    area = svg.find_element(By.CSS_SELECTOR, "g.plot-area")
    xd = [float(v) for v in area.get_attribute("data-x-domain").split()]
    yd = [float(v) for v in area.get_attribute("data-y-domain").split()]
    xr = [float(v) for v in area.get_attribute("data-x-range").split()]
    yr = [float(v) for v in area.get_attribute("data-y-range").split()]
    d = area.find_element(By.CSS_SELECTOR, 'path[data-series="stress_ratio"]').get_attribute("d")
    drawn = [(float(x), float(y)) for x, y in re.findall(r"[ML] ?(-?[\d.]+) (-?[\d.]+)", d)]
    curves = fetch_json(driver, "/v1/jobs/%s/curves?columns=displacement_mm,stress_ratio" % job_id)
    u = curves["columns"]["displacement_mm"]
    r = curves["columns"]["stress_ratio"]
    expected = [(xr[0] + (a - xd[0]) / (xd[1] - xd[0]) * (xr[1] - xr[0]),
                 yr[0] + (b - yd[0]) / (yd[1] - yd[0]) * (yr[1] - yr[0]))
                for a, b in zip(u, r) if a is not None and b is not None]
    check(len(expected) > 10, "the job has %d stress-ratio records" % len(expected))
    check(len(drawn) == len(expected),
          "the plot's path has one point per record (%d, %d)" % (len(drawn), len(expected)))
    worst = max(max(abs(p[0] - q[0]), abs(p[1] - q[1])) for p, q in zip(drawn, expected))
    # The path is written with 2 decimals: 0.005 px of rounding.
    check(worst <= 0.0051, "each path point is its record mapped through the axes "
          "(worst %.4f px)" % worst)
    check(min(r) >= yd[0] and max(r) <= yd[1] and max(u) <= xd[1], "the axes cover the curve")


def marker_points(svg, key):
    """The data values of the markers of series `key`, mapped back through the plot area."""
    area = svg.find_element(By.CSS_SELECTOR, "g.plot-area")
    dom = {k: [float(v) for v in area.get_attribute("data-" + k).split()]
           for k in ("x-domain", "y-domain", "x-range", "y-range")}

    def back(p, d, r):
        return d[0] + (p - r[0]) / (r[1] - r[0]) * (d[1] - d[0])

    out = []
    for m in area.find_elements(By.CSS_SELECTOR, 'g[data-series="%s"] .marker' % key):
        if m.tag_name == "circle":
            px, py = float(m.get_attribute("cx")), float(m.get_attribute("cy"))
        else:  # a 7.2 px square
            px, py = float(m.get_attribute("x")) + 3.6, float(m.get_attribute("y")) + 3.6
        out.append((back(px, dom["x-domain"], dom["x-range"]),
                    back(py, dom["y-domain"], dom["y-range"])))
    return out, dom


def check_series(driver, wait, base, shots):
    """A series of three stresses through the form, followed on its page to its envelope."""
    t0 = time.time()
    driver.get(base + "/submit")
    wait.until(ec.presence_of_element_located((By.ID, "f-series")))
    for key, value in dict(BOX, max_displacement="2").items():
        driver.find_element(By.ID, "f-" + key).send_keys(value)
    driver.find_element(By.ID, "f-label").send_keys("series <b>S1</b>")
    # A stress given twice: the series' 422 at the series field.
    stresses = driver.find_element(By.ID, "f-series")
    stresses.send_keys("50, 50, 150")
    driver.find_element(By.ID, "submit").click()
    wait.until(lambda d: d.find_element(By.ID, "error-series").text != "")
    check(driver.find_element(By.ID, "error-normal_stress").text == "",
          "the series' 422 is shown at the series field only: %r"
          % driver.find_element(By.ID, "error-series").text)
    stresses.clear()
    stresses.send_keys("50, 100, 150")
    driver.find_element(By.ID, "submit").click()
    wait.until(ec.url_matches(r"/series/[0-9a-f]{16}$"))
    series_id = driver.current_url.rsplit("/", 1)[1]
    WebDriverWait(driver, 10).until(lambda d: len(d.find_elements(
        By.CSS_SELECTOR, "#series-jobs a[href^='/jobs/']")) == 3)
    check(True, "the series page lists its three jobs, linked to their pages")
    WebDriverWait(driver, 90).until(lambda d: d.execute_script(
        "const s = document.querySelector('#status [data-status]');"
        "return s && ['succeeded', 'failed', 'cancelled'].includes(s.dataset.status);"))
    status = driver.find_element(By.CSS_SELECTOR, "#status [data-status]").get_attribute(
        "data-status")
    check(status == "succeeded", "the series page followed series %s to succeeded" % series_id)
    svg = WebDriverWait(driver, 30).until(lambda d: d.find_element(
        By.CSS_SELECTOR, 'figure[data-plot="envelope"] svg'))
    check(driver.find_element(By.ID, "series-label").text == "Label: series <b>S1</b>",
          "the series label is shown as text")
    env = fetch_json(driver, "/v1/series/%s/envelope" % series_id)
    for state in ("peak", "critical"):
        drawn, dom = marker_points(svg, state + "_points")
        points = [(p["normal_stress_kPa"], p["shear_stress_kPa"]) for p in env[state]["points"]]
        check(len(drawn) == len(points) == 3, "the plot has the 3 %s points" % state)
        # Coordinates are written with 2 decimals: 0.005 px, in data units.
        px = 0.0051 * max((dom["x-domain"][1] - dom["x-domain"][0]) /
                          abs(dom["x-range"][1] - dom["x-range"][0]),
                          (dom["y-domain"][1] - dom["y-domain"][0]) /
                          abs(dom["y-range"][1] - dom["y-range"][0]))
        worst = max(max(abs(a[0] - b[0]), abs(a[1] - b[1]))
                    for a, b in zip(sorted(drawn), sorted(points)))
        check(worst <= px, "each %s marker is its envelope point (worst %.2g kPa)" % (state, worst))
        # The fitted lines start at sigma_n = 0, at c': a negative c' (three noisy points of a
        # small box can give one) takes the shear axis below 0, else it starts at 0.
        c_low = min([0.0] + [env[s]["cohesion_kPa"] for s in ("peak", "critical")
                             if env[s].get("cohesion_kPa") is not None])
        check(dom["x-domain"][0] == 0 and (dom["y-domain"][0] == 0 if c_low == 0 else
                                           dom["y-domain"][0] <= c_low),
              "the axes start at 0 (the shear axis at c' %.3g kPa if that is below)" % c_low)
    table = driver.find_element(By.ID, "envelope").text
    check("%.4g" % env["peak"]["phi_deg"] in table and "c′ (kPa)" in table,
          "the envelope table shows peak phi' %.4g deg with units" % env["peak"]["phi_deg"])
    links = driver.find_element(By.ID, "downloads").text
    check(all(t in links for t in ("envelope (JSON)", "envelope (CSV)", "AGS4")),
          "the envelope JSON, CSV and AGS4 are linked")
    full_page_screenshot(driver, os.path.join(shots, "series.png"))
    driver.get(base + "/")
    wait.until(ec.presence_of_element_located((By.ID, "series-link")))
    driver.find_element(By.ID, "series-link").click()
    wait.until(ec.presence_of_element_located(
        (By.CSS_SELECTOR, 'tr[data-series="%s"]' % series_id)))
    check("succeeded" in driver.find_element(
        By.CSS_SELECTOR, 'tr[data-series="%s"]' % series_id).text,
          "the series list, linked from the history, shows the series succeeded")
    full_page_screenshot(driver, os.path.join(shots, "series-list.png"))
    print("series part in %.1f s" % (time.time() - t0))


def run(binary, shots):
    chromium = find_tool("chromium", "chromium-browser", "/usr/bin/chromium")
    driver_bin = find_tool("chromedriver", "/usr/bin/chromedriver")
    if not chromium or not driver_bin:
        print("SKIP: chromium or chromedriver is not installed (scripts/install-deps)")
        return 77
    shutil.rmtree(shots, ignore_errors=True)  # no stale pictures of an earlier run
    os.makedirs(shots, exist_ok=True)
    try:
        socket.gethostbyname("localhost")
    except OSError as e:
        # Selenium reaches chromedriver at "localhost": say so rather than time out on it.
        print("FAILED: 'localhost' does not resolve (%s); is /etc/hosts missing?" % e)
        return 1
    opts = webdriver.ChromeOptions()
    opts.binary_location = chromium
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
              "--window-size=1200,900", "--force-device-scale-factor=1"):
        opts.add_argument(a)
    driver = webdriver.Chrome(service=Service(driver_bin), options=opts)
    tmp = tempfile.mkdtemp(prefix="shearbox-pages-")
    try:
        proc, port = start_server(binary, tmp)
    except Exception:
        driver.quit()
        raise
    base = "http://127.0.0.1:%d" % port
    driver.set_script_timeout(30)
    wait = WebDriverWait(driver, 30)
    t0 = time.time()
    try:
        # The history, behind the token: asked for once.
        driver.get(base + "/")
        give_token(driver, wait)
        wait.until(ec.text_to_be_present_in_element((By.ID, "app"), "No jobs match"))
        check(True, "the history opened after the token was given")

        # The form: a normal stress the spec refuses; its 422 at its field.
        driver.get(base + "/submit")
        wait.until(ec.presence_of_element_located((By.ID, "submit-form")))
        check(not driver.find_element(By.ID, "token-dialog").is_displayed(),
              "the token was not asked for again")
        for key, value in BOX.items():
            driver.find_element(By.ID, "f-" + key).send_keys(value)
        driver.find_element(By.ID, "f-normal_stress").send_keys("-5")
        driver.find_element(By.ID, "f-label").send_keys(HOSTILE)
        driver.find_element(By.ID, "submit").click()
        wait.until(lambda d: d.find_element(By.ID, "error-normal_stress").text != "")
        err = driver.find_element(By.ID, "error-normal_stress").text
        check("normal_stress_kPa" in err or "kPa" in err or "must" in err,
              "the 422 is shown at the normal-stress field: %r" % err)
        field = driver.find_element(By.CSS_SELECTOR, '.field[data-pointer="/test/normal_stress_kPa"]')
        check("invalid" in field.get_attribute("class"), "the field is marked invalid")
        check(driver.find_element(By.ID, "error-friction").text == "",
              "no error at a field the 422 does not name")
        full_page_screenshot(driver, os.path.join(shots, "form.png"))

        # Corrected, it submits and the page follows the job to succeeded.
        ns = driver.find_element(By.ID, "f-normal_stress")
        ns.clear()
        ns.send_keys("100")
        driver.find_element(By.ID, "submit").click()
        wait.until(ec.url_matches(r"/jobs/[0-9a-f]{16}$"))
        job_id = driver.current_url.rsplit("/", 1)[1]
        saw, live = set(), []
        deadline = time.time() + 90
        while time.time() < deadline:
            # Read in one script: the page replaces its status block on every poll, so an element
            # found in one WebDriver call may be gone by the next.
            status, shown = driver.execute_script(
                "const s = document.querySelector('#status [data-status]');"
                "const t = [...document.querySelectorAll('#stage, #progress, #eta')];"
                "return [s ? s.dataset.status : null, t.map(e => e.textContent)];")
            saw.add(status)
            if status in ("queued", "running"):
                live.append(" / ".join(shown))
            if status in ("succeeded", "failed", "cancelled"):
                break
            time.sleep(0.2)
        print("statuses seen on the job page:", sorted(s for s in saw if s))
        print("live progress shown (stage / progress / time left):", sorted(set(live)))
        check(live and all(len(t.split(" / ")) == 3 for t in live),
              "while it ran, the page showed its stage, progress and time left")
        check(status == "succeeded", "the job page followed job %s to succeeded" % job_id)
        WebDriverWait(driver, 60).until(
            lambda d: d.execute_script("return document.body.dataset.ready") == "true")

        label = driver.find_element(By.ID, "job-label").text
        check(HOSTILE in label, "the hostile label is shown as text on the job page")
        check(driver.execute_script("return window.__pwned === undefined"),
              "the hostile label ran no script")
        check(len(driver.find_elements(By.CSS_SELECTOR, "#app script, #app img")) == 0,
              "the label made no elements")

        plots = [f.get_attribute("data-plot")
                 for f in driver.find_elements(By.CSS_SELECTOR, "figure[data-plot]")]
        print("plots on the page:", plots)
        for name in ("stress_ratio", "vertical_displacement", "normal_stress", "energy",
                     "rose_contact_normals", "rose_normal_force", "rose_shear_force"):
            check(name in plots, "the job page shows the %s plot" % name)
        check(any(p.startswith("field_e12_") for p in plots) and
              any(p.startswith("columns_") for p in plots),
              "the job page shows a strain field and the marked columns")
        check_curve_path(driver, job_id)
        params = driver.find_element(By.ID, "parameters").text
        check("peak_phi_ds_deg" in params and "deg" in params,
              "the derived parameters are listed with units")
        check("curves (CSV)" in driver.find_element(By.ID, "downloads").text,
              "the downloads are linked")
        full_page_screenshot(driver, os.path.join(shots, "job.png"))
        driver.save_screenshot(os.path.join(shots, "job-top.png"))
        for section in ("plots", "snapshot-plots"):
            driver.execute_script("document.getElementById(arguments[0]).scrollIntoView()", section)
            driver.save_screenshot(os.path.join(shots, "job-%s.png" % section))

        # The history lists it, label as text.
        driver.get(base + "/")
        wait.until(ec.presence_of_element_located((By.CSS_SELECTOR, 'tr[data-job="%s"]' % job_id)))
        row = driver.find_element(By.CSS_SELECTOR, 'tr[data-job="%s"]' % job_id)
        check(HOSTILE in row.find_element(By.CSS_SELECTOR, "td.label").text,
              "the history shows the hostile label as text")
        check("succeeded" in row.text, "the history shows the job succeeded")
        driver.get(base + "/?status=failed")
        wait.until(ec.text_to_be_present_in_element((By.ID, "app"), "No jobs match"))
        check(True, "the status filter leaves the succeeded job out")
        driver.get(base + "/?preset=D")
        wait.until(ec.presence_of_element_located((By.CSS_SELECTOR, 'tr[data-job="%s"]' % job_id)))
        full_page_screenshot(driver, os.path.join(shots, "history.png"))
        check(driver.execute_script("return window.__pwned === undefined"), "no script ran")
        check_series(driver, wait, base, shots)
        # The token never went into a URL: the server's log has every request path.
        log = open(os.path.join(tmp, "server.log")).read()
        check(TOKEN not in log, "the token is in no request the server logged")
        print("browser test passed in %.1f s" % (time.time() - t0))
        return 0
    except Exception as e:  # noqa: BLE001 - report, with the page as it was
        print("FAILED:", e)
        try:
            driver.save_screenshot(os.path.join(shots, "failure.png"))
            print("page text:", driver.find_element(By.TAG_NAME, "body").text[:2000])
        except Exception:  # noqa: BLE001
            pass
        print(open(os.path.join(tmp, "server.log")).read()[-4000:])
        return 1
    finally:
        driver.quit()
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        print(__doc__)
        sys.exit(2)
    sys.exit(run(sys.argv[1], sys.argv[2]))
