"""Shared fixtures: where the data files and the command line are (set by the ctest test
python.pytest; the defaults fit a build by the README's commands)."""
import os
import pathlib

import pytest

ROOT = pathlib.Path(os.environ.get("UUVMPC_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def cli():
    path = pathlib.Path(os.environ.get("UUVMPC_CLI", ROOT / "build/default/bin/uuvmpc"))
    if not path.exists():
        pytest.skip(f"command line not built: {path}")
    return path


@pytest.fixture(scope="session")
def jiaolong(root):
    import uuvmpc

    return uuvmpc.load_vehicle(root / "vehicles/jiaolong.toml")
