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


def data_skips_allowed():
    """As the C++ tests' rule (tests/test_support.h): where ../shared is present under CI
    (CI=true) or scripts/test (GRIDRL_REQUIRE_DATA_TESTS=1), a data test may not skip."""
    strict = (os.environ.get("CI", "").lower() == "true"
              or os.environ.get("GRIDRL_REQUIRE_DATA_TESTS") == "1")
    return not (strict and SHARED_DIR.is_dir())


def skip_data_test(why):
    """Skips saying why, or fails where data_skips_allowed() says the test must run."""
    if data_skips_allowed():
        pytest.skip(why)
    pytest.fail(f"../shared is present and this run requires every data test: {why}")


def shared_path(relative):
    """A file under ../shared, or a skip (skip_data_test) saying it is absent."""
    path = SHARED_DIR / relative
    if not path.exists():
        skip_data_test(f"{path} is absent (the shared feeders and data live in ../shared)")
    return str(path)
