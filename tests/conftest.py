import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import harness  # noqa: E402


@pytest.fixture(scope="session")
def clib(tmp_path_factory):
    """The generated C, compiled with the strict flags and loaded."""
    return harness.load(harness.build_library(tmp_path_factory.mktemp("c")))


# Under pytest-xdist (make test: -n auto) each worker collects its own
# results; the controller merges them for the report below.
def pytest_sessionfinish(session):
    if hasattr(session.config, "workeroutput"):              # an xdist worker
        session.config.workeroutput["rbm"] = harness.state()


@pytest.hookimpl(optionalhook=True)
def pytest_testnodedown(node, error):                         # the xdist controller
    if error is None and "rbm" in getattr(node, "workeroutput", {}):  # not a crashed worker
        harness.merge(node.workeroutput.pop("rbm"))             # once, even if called twice


def pytest_terminal_summary(terminalreporter):
    if harness.WORST or harness.DERIVATIVES:
        terminalreporter.section("accuracy per band")
        for line in harness.report():
            terminalreporter.write_line(line)
    for section, lines in sorted(harness.SUMMARY.items()):
        terminalreporter.section(section)
        for line in lines:
            terminalreporter.write_line(line)
