"""A campaign's report.html in a real headless browser (Debian's chromium through python3-selenium).

A synthetic campaign folder (campaign.json and the jobs' verdict.json, written here; one job not
run; axis values, a job id and a reason that need escaping) is reported by the real writer, then
the page is opened over file://: no console errors, every chart draws, the counts and every job's
verdict and measured values are report.json's (rounded as the page rounds them), failures come
before passes, nothing from the campaign's files is taken for markup, nothing is loaded from
elsewhere.

LAUV_CAMPAIGN_REPORT: the report writer, a command prefix the campaign folder is appended to
(default `lauv-hil campaign report`). LAUV_REPORT_SCREENSHOT: where to save a screenshot of the
whole page."""

import csv
import html.parser
import json
import math
import os
import re
import shlex
import shutil
import subprocess

import pytest

try:
    from selenium.webdriver.common.by import By
except ImportError:  # pragma: no cover - skipped below
    pass

from headless_chromium import browser, skip_without_chromium

pytestmark = skip_without_chromium

AXES = ["mission", "seed", "scenario"]  # mission has one value: the grid is seed x scenario
CRITERIA = ["depth_hold", "max_roll", "exit_ok", "fault_reported", "bridge_timing"]
HOSTILE_SCENARIO = '<b>bold</b> & "q"'
HOSTILE_REASON = "depth_hold: <script>window.__pwned = 1</script> 1.23 m & more"


# The page's number formats (bridge/campaign/campaign_report_model.h).
def fmt_measured(x):
    if 1e4 <= abs(x) < 1e15:
        return "{:.0f}".format(x)
    return "{:.4g}".format(x)


def fmt_fixed(x, decimals):
    return "{:.{}f}".format(x, decimals)


def fmt_percent(fraction):
    return "{:.1f}%".format(100.0 * fraction)


def trace(seed, bad):
    t = [0.15 * i for i in range(400)]
    depth = [2.0 * (1 - math.exp(-x / 8)) + (0.9 * math.sin(x / 3) if bad else 0.02 * math.sin(seed * x)) for x in t]
    roll = [(30 if bad else 6) * math.sin(x / 2 + seed) * math.exp(-x / 40) for x in t]
    depth[200] = None  # a gap in the line
    return {"t_s": t, "depth_m": depth, "roll_deg": roll, "pitch_deg": [0.0] * len(t)}


def criterion(name, passed, measured, limit, unit, applicable=True, timing=False):
    return {"name": name, "applicable": applicable, "passed": passed, "timing": timing, "measured": measured,
            "unit": unit, "limit": limit, "detail": "{} = {} {}".format(name, measured, unit)}


def make_campaign(root):
    """Nine jobs (3 seeds x 3 scenarios): 2 fail, 1 invalid, 1 not run, 5 pass."""
    jobs = []
    index = 0
    for scenario in ["none", "fin-jam", HOSTILE_SCENARIO]:
        for seed in ["1", "2", "3"]:
            job_id = "j{:03d}-s{}".format(index, seed) if index != 7 else "j007_it's&co"
            jobs.append({"id": job_id, "index": index, "axes": {"mission": "dive", "seed": seed, "scenario": scenario},
                         "seed": int(seed)})
            index += 1
    with open(os.path.join(root, "campaign.json"), "w") as f:
        json.dump({"name": "dive <faults> & seeds", "file": "campaign.yaml", "axes": AXES, "criteria": CRITERIA,
                   "jobs": jobs}, f)
    verdicts = {0: "invalid", 2: None, 4: "fail", 7: "fail"}
    for i, job in enumerate(jobs):
        folder = os.path.join(root, "jobs", job["id"])
        os.makedirs(folder)
        verdict = verdicts.get(i, "pass")
        if verdict is None:
            continue  # not run: the folder is there, no verdict.json
        scenario = job["axes"]["scenario"]
        depth_err = {4: 1.234567, 7: 0.75}.get(i, 0.0312 * (i + 1))
        roll = 31.5 if i == 7 else 4.25 + i
        crits = [criterion("depth_hold", depth_err < 0.5, depth_err, "< 0.5", "m"),
                 criterion("max_roll", roll < 25, roll, "< 25", "deg"),
                 criterion("exit_ok", True, 0, "== 0", ""),
                 criterion("fault_reported", True, 12345.678 if scenario != "none" else None, "within 5 s", "s",
                           applicable=scenario != "none"),
                 criterion("bridge_timing", verdict != "invalid", 0.0123456 if verdict == "invalid" else 0.00081234,
                           "< 0.005", "s", timing=True)]
        reasons = [c["detail"] for c in crits if c["applicable"] and not c["passed"]]
        if i == 7:
            reasons.append(HOSTILE_REASON)
        with open(os.path.join(folder, "verdict.json"), "w") as f:
            json.dump({"id": job["id"], "verdict": verdict, "reasons": reasons, "criteria": crits, "axes": job["axes"],
                       "timing": {"step_lateness_p99_s": 0.0004567 * (i + 1), "job_wall_s": 61.25 + i,
                                  "overhead_s": 1.005 + 0.1 * i},
                       "trace": trace(int(job["axes"]["seed"]), verdict != "pass")}, f)
    return {"jobs": 9, "pass": 5, "fail": 2, "invalid": 1, "not_run": 1}


def run_report(folder):
    command = shlex.split(os.environ.get("LAUV_CAMPAIGN_REPORT", "lauv-hil campaign report"))
    if shutil.which(command[0]) is None:
        pytest.skip("the report writer `{}` is not there (set LAUV_CAMPAIGN_REPORT)".format(command[0]))
    done = subprocess.run(command + [str(folder)], capture_output=True, text=True, timeout=120)
    # 1: a job failed, was invalid or did not run (this campaign has such jobs), the report written.
    assert done.returncode in (0, 1), "{} exited {}: {}{}".format(command, done.returncode, done.stdout, done.stderr)
    assert (folder / "report.json").exists(), done.stderr


class _Tags(html.parser.HTMLParser):
    """The page's tags as served, before any script runs."""

    def __init__(self):
        super().__init__()
        self.tags = []

    def handle_starttag(self, tag, attrs):
        self.tags.append((tag, dict(attrs)))


# Everything the checks need from the page, in one round trip.
PAGE_FACTS = r"""
const cells = (row, sel, key) => Object.fromEntries([...row.querySelectorAll(sel)].map(
    td => [td.getAttribute(key), {text: td.textContent.trim(), cls: td.className}]));
const rows = sel => [...document.querySelectorAll(sel)].map(r => ({
    job: r.getAttribute('data-job'), verdict: r.getAttribute('data-verdict'),
    verdictText: (r.querySelector('[data-field=verdict]') || {textContent: ''}).textContent.trim(),
    axes: cells(r, 'td[data-axis]', 'data-axis'), criteria: cells(r, 'td[data-criterion]', 'data-criterion'),
    fields: cells(r, 'td[data-field]', 'data-field'),
    reasons: [...r.querySelectorAll('ul.reasons li')].map(li => li.textContent)}));
const counts = Object.fromEntries([...document.querySelectorAll('[data-count]')].map(
    e => [e.getAttribute('data-count'), e.textContent.trim()]));
const svgs = [...document.querySelectorAll('svg')].map(s => {
    const r = s.getBoundingClientRect();
    return {id: s.id || s.getAttribute('data-axis') || s.getAttribute('data-signal'), w: r.width, h: r.height,
            drawn: s.querySelectorAll('rect,polyline,path,circle').length};});
const grid = [...document.querySelectorAll('#grid-table td[data-ran]')].map(
    td => ({pass: +td.getAttribute('data-pass'), ran: +td.getAttribute('data-ran'), text: td.textContent}));
return {counts, passRate: document.getElementById('pass-rate').textContent.trim(),
        name: document.getElementById('campaign-name').textContent, svgs, grid,
        jobs: rows('#jobs-table tbody tr'), failures: rows('#failures-table tbody tr'),
        worst: [...document.querySelectorAll('#worst figure[data-job]')].map(f => f.getAttribute('data-verdict')),
        bold: document.querySelectorAll('b').length, pwned: window.__pwned || 0,
        title: document.title};
"""


def expected_cell(crit):
    if not crit["applicable"]:
        return "n/a", "c-na"
    text = "\u2014" if crit["measured"] is None else fmt_measured(crit["measured"])
    return text, "c-pass" if crit["passed"] else "c-fail"


def test_the_report_page_shows_the_campaign(tmp_path):
    folder = tmp_path / "campaign"
    folder.mkdir()
    expected_counts = make_campaign(str(folder))
    run_report(folder)

    with open(folder / "report.json") as f:
        report = json.load(f)
    assert report["counts"] == expected_counts
    assert report["pass_rate"] == pytest.approx(5 / 8)
    assert [job["id"] for job in report["jobs"]] == [j["id"] for j in json.load(open(folder / "campaign.json"))["jobs"]]
    with open(folder / "report.csv", newline="") as f:
        table = list(csv.reader(f))
    assert table[0][:5] == ["id"] + AXES + ["verdict"]
    assert table[0][5:7] == ["depth_hold", "depth_hold passed"]
    assert table[0][-4:] == ["step_lateness_p99_s", "job_wall_s", "overhead_s", "reasons"]
    assert [row[0] for row in table[1:]] == [job["id"] for job in report["jobs"]]
    assert HOSTILE_REASON in table[1 + 7][-1]

    page = (folder / "report.html").read_text()
    tags = _Tags()
    tags.feed(page)
    # Self-contained: nothing fetched, no script files; the rows are in the markup itself.
    assert not re.search(r"""(src|href)\s*=\s*["']?\s*(https?:)?//""", page, re.I)
    assert not re.search(r"url\(\s*['\"]?(https?:)?//", page, re.I)
    assert not [a for tag, a in tags.tags if tag in ("script", "img", "link", "iframe") and ("src" in a or "href" in a)]
    assert sum(1 for tag, a in tags.tags if tag == "tr" and "data-job" in a) == 9 + 3  # every job, and the failures

    driver = browser(tmp_path)
    try:
        driver.get((folder / "report.html").as_uri())
        facts = driver.execute_script(PAGE_FACTS)
        screenshot = os.environ.get("LAUV_REPORT_SCREENSHOT")
        if screenshot:
            height = driver.execute_script("return document.documentElement.scrollHeight")
            driver.set_window_size(1400, min(max(height, 1000), 12000))
            driver.save_screenshot(screenshot)
        errors = [e for e in driver.get_log("browser") if e["level"] == "SEVERE"]
    finally:
        driver.quit()
    assert errors == [], errors

    # Text from the campaign's files is text, never markup.
    assert facts["bold"] == 0 and facts["pwned"] == 0
    assert facts["name"] == "dive <faults> & seeds"

    assert facts["svgs"], "no chart on the page"
    for svg in facts["svgs"]:
        assert svg["w"] > 0 and svg["h"] > 0, svg
        assert svg["drawn"] > 0, svg
    assert len([s for s in facts["svgs"] if s["id"] in AXES]) == len(AXES)  # one bar chart per axis

    counts = report["counts"]
    assert facts["counts"] == {key: str(counts[key]) for key in ("jobs", "pass", "fail", "invalid", "not_run")}
    assert facts["passRate"] == fmt_percent(report["pass_rate"])

    # The grid: seed x scenario (mission has one value), every job in it once.
    assert len(facts["grid"]) == 9
    assert sum(c["pass"] for c in facts["grid"]) == counts["pass"]
    assert sum(c["ran"] for c in facts["grid"]) == counts["jobs"] - counts["not_run"]
    assert all("{}/{}".format(c["pass"], c["ran"]) in c["text"] for c in facts["grid"])

    rows = {row["job"]: row for row in facts["jobs"]}
    assert len(rows) == len(report["jobs"]) == len(facts["jobs"])
    for job in report["jobs"]:
        row = rows[job["id"]]
        assert row["verdict"] == job["verdict"]
        assert row["verdictText"] == job["verdict"].replace("_", " ")
        assert {a: cell["text"] for a, cell in row["axes"].items()} == job["axes"]
        for name in CRITERIA:
            cell = row["criteria"][name]
            if name not in job["criteria"]:
                assert cell["text"] == "", (job["id"], name)
                continue
            text, cls = expected_cell(job["criteria"][name])
            assert cell["text"] == text, (job["id"], name, cell)
            assert cls in cell["cls"].split(), (job["id"], name, cell)
        timing = job["timing"]
        for field, key, scale, decimals in (("step_lateness_p99_ms", "step_lateness_p99_s", 1000.0, 3),
                                            ("job_wall_s", "job_wall_s", 1.0, 1), ("overhead_s", "overhead_s", 1.0, 2)):
            value = timing[key]
            assert row["fields"][field]["text"] == ("" if value is None else fmt_fixed(value * scale, decimals)), \
                (job["id"], field)

    # Failures first: in the table of every job and in the failures' own table (with every reason).
    order = [row["verdict"] for row in facts["jobs"]]
    bad = [i for i, v in enumerate(order) if v in ("fail", "invalid")]
    good = [i for i, v in enumerate(order) if v == "pass"]
    assert bad and good and max(bad) < min(good), order
    failed = {job["id"]: job for job in report["jobs"] if job["verdict"] in ("fail", "invalid")}
    assert [row["job"] for row in facts["failures"]] == [row["job"] for row in facts["jobs"] if row["job"] in failed]
    for row in facts["failures"]:
        assert row["verdictText"] == failed[row["job"]]["verdict"]
        assert row["reasons"] == failed[row["job"]]["reasons"]
    assert HOSTILE_REASON in [r for row in facts["failures"] for r in row["reasons"]]

    # The worst jobs' plots: the failed and invalid ones first (8 ran, 6 plotted).
    assert facts["worst"] == ["fail", "fail", "invalid", "pass", "pass", "pass"]
