"""Fixtures of the wheel-rail contact tests.

The Manchester contact benchmark's profile files are not shipped with the project: they are read from
``<repo>/../shared/reference/profiles`` (where CI clones them), or from ``$LONGTRAIN_SHARED/reference/profiles``
if that variable is set; tests that need them skip when they are absent.
"""
import os
import pathlib

import pytest

from wagon_exudyn.wheel_rail.contact import ContactTable
from wagon_exudyn.wheel_rail.profiles import s1002, uic60

_REPO = pathlib.Path(__file__).resolve().parents[2]
_SHARED = pathlib.Path(os.environ.get("LONGTRAIN_SHARED", _REPO.parent / "shared"))
BENCHMARK = _SHARED / "reference" / "profiles"


@pytest.fixture(scope="session")
def benchmark_dir() -> pathlib.Path:
    if not (BENCHMARK / "MBench_S1002_v3.prw").exists():
        pytest.skip(f"Manchester benchmark profiles not found in {BENCHMARK}")
    return BENCHMARK


@pytest.fixture(scope="session")
def wheel():
    return s1002()


@pytest.fixture(scope="session")
def rail():
    return uic60()


@pytest.fixture(scope="session")
def table(wheel, rail):
    """S1002 on UIC60 1:40, gauge 1435 mm, flange backs 1360 mm, r0 460 mm (the benchmark's case)."""
    return ContactTable(wheel, rail)
