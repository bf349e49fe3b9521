"""The real measurements the tests check against (never fit to): the directory ``shared/data``
beside the repository, ``REPO.parent / "shared" / "data"``. A clone without it skips those
tests with the reason."""
from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
DATA = REPO.parent / "shared" / "data"
#: the CWRU bearing data set: ``<number>.mat`` records of its drive-end SKF 6205
CWRU = DATA / "cwru"
needs_cwru = pytest.mark.skipif(not CWRU.is_dir(),
                                reason=f"CWRU records not available (looked in {CWRU})")
#: CWRU's fault frequencies of the SKF 6205 (its README), multiples of the shaft frequency
CWRU_ORDERS = {"ftf": 0.39828, "bpfo": 3.5848, "bpfi": 5.4152, "bsf": 2.357}
