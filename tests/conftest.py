import pytest

from _paths import SHIPS


@pytest.fixture
def tanker_file():
    return SHIPS / "esso_190k.yaml"


@pytest.fixture
def tanker(tanker_file):
    from shipman.io.ship import load_ship
    return load_ship(tanker_file)
