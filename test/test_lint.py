"""The lint checks a ROS 2 ament_python package carries (flake8, pep257), as ruff with the
repository's ``ruff.toml``: the tree must be clean."""
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.linter

REPO = Path(__file__).resolve().parent.parent


def test_ruff_is_clean():
    run = subprocess.run([sys.executable, "-m", "ruff", "check", "--no-cache", "."], cwd=REPO,
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr
