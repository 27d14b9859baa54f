"""generated/REPORT.md and REPORT.html (fresh like the rest of generated/:
tests/test_generator.py): the accuracy `make report` measured covers every
function, band and precision and is within the bounds, its plots are there,
and the HTML renders in headless Chromium with its mathematics as MathML."""
import json
import re
import shutil
import subprocess

import pytest

import firmware
from cases import CASES, bound
from harness import ROOT, functions

from derive import catalogue  # noqa: E402

GENERATED = ROOT / "generated"
HTML = GENERATED / "REPORT.html"


def test_accuracy_is_measured_for_every_function_within_the_bounds():
    """A function added without `make report` fails here."""
    measured = json.loads((GENERATED / "report" / "accuracy.json").read_text())
    for f in functions():
        assert f.name in measured, f"{f.name} not measured: run `make report`"
        for precision in ("double", "float"):
            bands = measured[f.name][precision]
            assert sorted(bands) == sorted(CASES[f.name].bands), (f.name, "run `make report`")
            assert all(e <= bound(f.name, precision) for e in bands.values()), (f.name, bands)


def test_every_module_has_its_plot_in_the_report():
    text = (GENERATED / "REPORT.md").read_text()
    for module in catalogue.MODULES:
        plot = f"report/accuracy_{module}.png"
        assert (GENERATED / plot).stat().st_size > 10_000 and f"({plot})" in text, plot


def _chromium():
    found = shutil.which("chromium") or shutil.which("chromium-browser")
    if found is None:
        firmware.unavailable("chromium not installed: apt-get install chromium (.ci/run does)")
    return [found, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars"]


def test_html_renders_in_chromium(tmp_path):
    """Chromium parses every formula as MathML (none left as an error
    element), and a screenshot of the page is not blank."""
    url = HTML.as_uri()
    dom = subprocess.run([*_chromium(), "--dump-dom", url], capture_output=True, text=True,
                         timeout=120, check=True).stdout
    formulas = len(re.findall(r"<math\b", HTML.read_text()))
    assert formulas > 500 and len(re.findall(r"<math\b", dom)) == formulas
    assert "<merror" not in dom and "<img" in dom
    shot = tmp_path / "report.png"
    subprocess.run([*_chromium(), "--window-size=1200,1600", f"--screenshot={shot}", url],
                   capture_output=True, timeout=120, check=True)
    assert shot.stat().st_size > 50_000             # a blank page compresses to a few kB


@pytest.mark.parametrize("name", ["so3_log", "rot_to_quat", "rot_to_euler_zyx"])
def test_report_shows_each_function(name):
    """Its branches, operation counts and C signatures, in both forms."""
    md, html = (GENERATED / "REPORT.md").read_text(), HTML.read_text()
    assert f"### `rbm_{name}`" in md and f'id="{name}"' in html
    section = md.split(f"### `rbm_{name}`")[1].split("\n### ")[0]
    assert "operations before CSE" in section and f"rbm_{name}_f(" in section
