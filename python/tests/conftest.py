"""Where the tests find the build (the gridrl CLI they compare with) and the shared data."""

import os
import pathlib

import pytest

SOURCE_DIR = pathlib.Path(__file__).resolve().parents[2]
BINARY_DIR = pathlib.Path(os.environ.get("GRIDRL_BINARY_DIR", SOURCE_DIR / "build"))
# As the C++ tests: the OpenDSS feeders and the Iowa data live in ../shared next to the checkout.
SHARED_DIR = SOURCE_DIR.parent / "shared"


@pytest.fixture(scope="session")
def gridrl_cli():
    cli = BINARY_DIR / "gridrl"
    if not cli.exists():
        pytest.skip(f"no gridrl CLI at {cli} (set GRIDRL_BINARY_DIR)")
    return str(cli)


def shared_path(relative):
    """A file under ../shared, or a skip saying it is absent."""
    path = SHARED_DIR / relative
    if not path.exists():
        pytest.skip(f"{path} is absent (the shared feeders and data live in ../shared)")
    return str(path)
