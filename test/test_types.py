"""The ROS-free core type-checks: mypy, configured in setup.cfg (``[mypy]``: the checked files
and how strictly), finds no error."""
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = [pytest.mark.linter, pytest.mark.slow]

REPO = Path(__file__).resolve().parent.parent


def test_core_passes_mypy():
    run = subprocess.run([sys.executable, "-m", "mypy", "--config-file", "setup.cfg"], cwd=REPO,
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout + run.stderr
    assert run.stdout.startswith("Success: no issues found"), run.stdout
