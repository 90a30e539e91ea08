"""Where the tests find the repository's ship files and the shared data.

A module of its own, not ``conftest``: ``tests/study`` has a conftest too, and
``from conftest import ...`` gets whichever pytest imported last."""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHIPS = ROOT / "ships"
SHARED = ROOT.parent / "shared"
