"""Debian's chromium, headless, through python3-selenium, for the tests of the project's pages
(the live view, a campaign's report): `skip_without_chromium` marks a test module, `browser`
opens a browser with its own profile in the test's folder and the console log kept."""

import shutil

import pytest

CHROMIUM = shutil.which("chromium")
CHROMEDRIVER = shutil.which("chromedriver")

try:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
except ImportError:  # pragma: no cover - the skip says what is missing
    webdriver = None

skip_without_chromium = pytest.mark.skipif(
    webdriver is None or CHROMIUM is None or CHROMEDRIVER is None,
    reason="needs Debian's chromium, chromium-driver and python3-selenium (tools/install-deps installs them)")


def browser(tmp_path, width=1400, height=1000):
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for argument in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size={},{}".format(width, height),
                     "--user-data-dir={}".format(tmp_path / "chromium-profile")):
        options.add_argument(argument)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
