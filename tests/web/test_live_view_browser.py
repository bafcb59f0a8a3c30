"""The live view (lauv-hil run --web) in a real headless browser (Debian's chromium through
python3-selenium), against a real-time run of the real LAUV's serial devices with the on-board
software (lauv-onboard-serial) flying its dive: the page shows the vehicle's depth as truth.csv
has it, the six devices, charts that draw and move; a fault added from the page is in `ctl faults`
and in events.jsonl with the page as its origin; pause from the page pauses the run. Without the
token: 401/403 and no data; another origin: refused. A page that never reads and 20 pages coming
and going: updates dropped and counted, the daemon's memory bounded.

LAUV_HIL, LAUV_ONBOARD_SERIAL: the binaries. LAUV_WEB_SCREENSHOT: where to save the screenshot
(README's docs/web-view.png is made so: tools/web-screenshot)."""

import base64
import csv
import json
import os
import socket
import subprocess
import time
import urllib.error
import urllib.request

import pytest

from lauv_hil_ctl import start_run, wait_until

LAUV_HIL = os.environ.get("LAUV_HIL", "lauv-hil")
ONBOARD = os.environ.get("LAUV_ONBOARD_SERIAL", "lauv-onboard-serial")
try:
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select
except ImportError:  # pragma: no cover - skipped below
    pass

from headless_chromium import browser, skip_without_chromium

pytestmark = skip_without_chromium


def http_status(url, headers=None):
    request = urllib.request.Request(url, headers=headers or {})
    try:
        with urllib.request.urlopen(request, timeout=10) as reply:
            return reply.status, reply.read().decode()
    except urllib.error.HTTPError as error:
        return error.code, error.read().decode()


def websocket_upgrade(port, token, origin=None, rcvbuf=None):
    """A WebSocket handshake by hand; returns (status, socket) with the socket still open."""
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    if rcvbuf:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, rcvbuf)
    s.settimeout(10)
    s.connect(("127.0.0.1", port))
    lines = ["GET /ws?token={} HTTP/1.1".format(token), "Host: 127.0.0.1:{}".format(port), "Upgrade: websocket", "Connection: Upgrade",
             "Sec-WebSocket-Version: 13", "Sec-WebSocket-Key: " + base64.b64encode(os.urandom(16)).decode()]
    if origin:
        lines.append("Origin: " + origin)
    s.sendall(("\r\n".join(lines) + "\r\n\r\n").encode())
    head = b""
    while b"\r\n\r\n" not in head:
        chunk = s.recv(1)
        if not chunk:
            break
        head += chunk
    status = int(head.split(b" ", 2)[1]) if head.startswith(b"HTTP/1.1 ") else 0
    return status, s


def truth_depth_at(truth_csv, t_s):
    """truth.csv's depth at the row nearest t_s (100 Hz rows), or None before it is written."""
    best = None
    with open(truth_csv, newline="") as f:
        for row in csv.DictReader(f):
            t = float(row["t_sim_s"])
            if best is None or abs(t - t_s) < abs(best[0] - t_s):
                best = (t, float(row["depth_m"]))
            if t > t_s + 0.05:
                break
    return best[1] if best is not None and abs(best[0] - t_s) <= 0.01 else None


def rss_kib(pid):
    with open("/proc/{}/status".format(pid)) as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    return 0


@pytest.fixture
def flying(tmp_path):
    tty = tmp_path / "tty"
    run_dir = str(tmp_path / "run")
    arguments = ["--config", "lauv-serial", "--set", "serial.tty_dir={}".format(tty), "--duration", "300",
                 "--web", "127.0.0.1:0"]
    with start_run(arguments, run_dir=run_dir, lauv_hil=LAUV_HIL, timeout_s=60) as run:
        onboard_log = open(str(tmp_path / "onboard.log"), "w")
        onboard = subprocess.Popen([ONBOARD, "--tty-dir", str(tty), "--depth", "2", "--heading", "45",
                                    "--duration", "250"], stdout=onboard_log, stderr=subprocess.STDOUT,
                                   cwd=str(tmp_path))
        try:
            wait_until(lambda: os.path.exists(run_dir + "/web-url"), 30, "the run's web-url")
            with open(run_dir + "/web-url") as f:
                url = f.read().strip()
            yield run, url, tmp_path
        finally:
            onboard.terminate()
            onboard.wait(timeout=30)
            onboard_log.close()


def test_the_page_shows_the_run_and_drives_it(flying):
    run, url, tmp_path = flying
    port = int(url.split(":")[2].split("/")[0])
    token = url.split("token=")[1]
    base = "http://127.0.0.1:{}".format(port)

    # Without the token: no page, no data; a wrong one: forbidden; another origin: refused.
    status, body = http_status(base + "/")
    assert status == 401 and "token" in body and "depth" not in body
    status, body = http_status(base + "/api/snapshot")
    assert status == 401 and "vehicles" not in body
    assert http_status(base + "/api/snapshot?token=" + "0" * 64)[0] == 403
    status, s = websocket_upgrade(port, token, origin="http://evil.example")
    s.close()
    assert status == 403
    status, s = websocket_upgrade(port, "wrong")
    s.close()
    assert status == 403

    driver = browser(tmp_path)
    try:
        driver.get(url)
        wait_until(lambda: driver.find_element(By.TAG_NAME, "body").get_attribute("data-ready") == "1", 30,
                   "the page's first update")

        # The vehicle dives under the on-board software; the page's depth is truth.csv's at the
        # same virtual time.
        def dived():
            text = driver.find_element(By.ID, "depth").text
            return text not in ("", "-", "—") and float(text.split()[0]) > 1.0
        wait_until(dived, 120, "the vehicle below 1 m on the page")
        depth_text = driver.find_element(By.ID, "depth").text
        t_text = driver.find_element(By.ID, "t-sim-sample").text
        page_depth, page_t = float(depth_text.split()[0]), float(t_text.split()[0])
        truth_csv = run.run_dir + "/truth.csv"
        wait_until(lambda: truth_depth_at(truth_csv, page_t) is not None, 30, "truth.csv at t = {}".format(page_t))
        truth = truth_depth_at(truth_csv, page_t)
        assert abs(page_depth - truth) < 0.1, (page_depth, truth, page_t)

        # The six serial devices, each with its state and health.
        rows = driver.find_elements(By.CSS_SELECTOR, "#devices tr.device")
        ids = sorted(r.get_attribute("data-id") for r in rows)
        assert ids == sorted(["serial/broom", "serial/scrtv4", "serial/keller", "serial/ahrs", "serial/umodem",
                              "serial/gps"]), ids
        for r in rows:
            assert any(state in r.text for state in ("answering", "waiting")), r.text
            assert any(health in r.text for health in ("normal", "booting", "error", "failure")), r.text

        # The strip charts draw, and move as the run goes on.
        def chart(name):
            return driver.execute_script("return document.getElementById(arguments[0]).toDataURL();", name)
        blank = driver.execute_script(
            "const c = document.getElementById('chart-depth'); const b = document.createElement('canvas');"
            "b.width = c.width; b.height = c.height; return b.toDataURL();")
        first = {name: chart(name) for name in ("chart-depth", "chart-attitude", "chart-heading", "chart-plan")}
        for name, image in first.items():
            assert image != blank, name + " is blank"
        updates = int(driver.find_element(By.TAG_NAME, "body").get_attribute("data-updates"))
        wait_until(lambda: int(driver.find_element(By.TAG_NAME, "body").get_attribute("data-updates")) >= updates + 10,
                   30, "ten more updates")
        wait_until(lambda: chart("chart-depth") != first["chart-depth"], 30, "the depth chart to move")

        # A fin jam from the shipped scenarios, added from the page.
        Select(driver.find_element(By.ID, "scenario")).select_by_visible_text("fin-jam")
        driver.find_element(By.ID, "add-scenario").click()
        wait_until(lambda: driver.find_element(By.ID, "action-result").text != "", 10, "the page's confirmation")
        assert driver.find_element(By.ID, "action-error").text == ""
        listed = run.client.faults()["faults"]
        jam = [f for f in listed if f["name"] == "port-fin-jam"]
        assert len(jam) == 1 and jam[0]["kind"] == "fin_stuck", listed
        assert jam[0]["origin"].startswith("web view (127.0.0.1:"), jam[0]
        wait_until(lambda: driver.find_elements(By.CSS_SELECTOR, "#faults tr.fault[data-id='{}']".format(jam[0]["id"])),
                   10, "the fault in the page's table")

        # A fault the schema refuses: the page shows why, nothing is added.
        driver.find_element(By.ID, "fault-json").clear()
        driver.find_element(By.ID, "fault-json").send_keys('{"name": "bad", "kind": "fin_stuck", "target": {"fin": 9}}')
        driver.find_element(By.ID, "add-fault").click()
        wait_until(lambda: driver.find_element(By.ID, "action-error").text != "", 10, "the page's error")
        assert len(run.client.faults()["faults"]) == len(listed)

        # Pause and resume from the page.
        driver.find_element(By.ID, "pause").click()
        wait_until(lambda: run.client.status()["paused"], 10, "the run to pause")
        driver.find_element(By.ID, "resume").click()
        wait_until(lambda: not run.client.status()["paused"], 10, "the run to resume")

        # A page that never reads, and 20 pages coming and going: updates dropped and counted,
        # the daemon's memory bounded, the browser's page still served.
        rss_before = rss_kib(run.process.pid)
        status, stalled = websocket_upgrade(port, token, rcvbuf=4096)
        assert status == 101
        for _ in range(20):
            status, s = websocket_upgrade(port, token)
            assert status == 101
            s.close()
        wait_until(lambda: run.client.status()["web"]["updates_dropped"] > 20, 60, "updates dropped for the stalled page")
        web = run.client.status()["web"]
        assert web["pages"] >= 2  # the browser and the stalled one
        assert web["pages_connected"] >= 22
        growth = rss_kib(run.process.pid) - rss_before
        assert growth < 32 * 1024, "daemon memory grew by {} KiB".format(growth)
        updates = int(driver.find_element(By.TAG_NAME, "body").get_attribute("data-updates"))
        wait_until(lambda: int(driver.find_element(By.TAG_NAME, "body").get_attribute("data-updates")) > updates + 5,
                   30, "the browser still updated beside the stalled page")
        stalled.close()

        body = driver.find_element(By.TAG_NAME, "body")
        print("page redraw of every chart: last {} ms, max {} ms, at {} samples".format(
            body.get_attribute("data-draw-ms"), body.get_attribute("data-draw-ms-max"), body.get_attribute("data-draw-samples")))
        screenshot = os.environ.get("LAUV_WEB_SCREENSHOT") or str(tmp_path / "web-view.png")
        driver.save_screenshot(screenshot)
        errors = [e for e in driver.get_log("browser") if e["level"] == "SEVERE"]
        assert errors == [], errors
    finally:
        driver.quit()

    timing = run.client.timing()
    print("step lateness with the page, the stalled page and 20 more: p50 {:.3f} ms, p99 {:.3f} ms, max {:.3f} ms".format(
        timing["step_lateness"]["p50_s"] * 1e3, timing["step_lateness"]["p99_s"] * 1e3,
        timing["step_lateness"]["max_s"] * 1e3))
    assert run.stop() == 0
    with open(run.run_dir + "/events.jsonl") as f:
        events = [json.loads(line) for line in f]
    actions = [e for e in events if e["event"] == "control_action" and e.get("detail", "").startswith("web view (127.0.0.1:")]
    kinds = [a["detail"].split(": ", 1)[1].split(" ", 1)[0] for a in actions]
    assert kinds == ["add-fault", "pause", "resume"], kinds
    assert any(e["event"] == "fault_added" and "port-fin-jam" in e.get("detail", "") for e in events)
    with open(run.run_dir + "/summary.json") as f:
        summary = json.load(f)
    assert summary["web"]["pages_connected"] >= 22
    assert summary["web"]["refused_no_token"] >= 2 and summary["web"]["refused_origin"] >= 1
