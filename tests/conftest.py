"""Shared fixtures: the real data in ../shared/data (never copied into the repository),
a virtual CAN channel."""

import os
import uuid
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED_DATA = Path(os.environ.get("STX_SHARED_DATA", REPO.parent / "shared" / "data"))


@pytest.fixture(scope="session")
def shared_data() -> Path:
    """``../shared/data``; CI sets STX_REQUIRE_DATA=1 so that its absence fails, not skips."""
    if not SHARED_DATA.is_dir():
        if os.environ.get("STX_REQUIRE_DATA"):
            pytest.fail(f"shared data not found at {SHARED_DATA}")
        pytest.skip(f"shared data not found at {SHARED_DATA}")
    return SHARED_DATA


@pytest.fixture
def channel():
    """``(name, bus)``: a fresh python-can virtual channel and a receiver listening on it."""
    import can

    name = f"stx-test-{uuid.uuid4().hex[:8]}"
    bus = can.Bus(interface="virtual", channel=name)
    yield name, bus
    bus.shutdown()
