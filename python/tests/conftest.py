"""Shared fixtures of the Python tests (run by CTest: python/CMakeLists.txt).

Environment (CTest sets it): HINDSIGHT_PYTHON_DIR, the build-tree folder that
holds the package; HINDSIGHT_CLI, the command-line tool the results are
compared with; HINDSIGHT_SOURCE_DIR, HINDSIGHT_BUILD_DIR, HINDSIGHT_PYTHON.
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest

_PYTHON_DIR = os.environ.get("HINDSIGHT_PYTHON_DIR")
if _PYTHON_DIR:  # the package under test, before any installed one
    sys.path.insert(0, _PYTHON_DIR)

SOURCE_DIR = Path(os.environ.get("HINDSIGHT_SOURCE_DIR", Path(__file__).resolve().parents[2]))


def run_cli(*args, cwd=None, check=True):
    """Runs the hindsight CLI; returns the CompletedProcess (text)."""
    cli = os.environ.get("HINDSIGHT_CLI")
    if not cli:
        pytest.skip("HINDSIGHT_CLI is not set: the command-line tool is not built")
    done = subprocess.run([cli, *map(str, args)], cwd=cwd, capture_output=True, text=True)
    if check and done.returncode != 0:
        raise AssertionError(f"hindsight {' '.join(map(str, args))} failed:\n{done.stderr}")
    return done


@pytest.fixture(scope="session")
def example_store(tmp_path_factory):
    """The built-in example deployment (8 scenes) as a store, written by the CLI."""
    path = tmp_path_factory.mktemp("example") / "ex.db"
    run_cli("example", "--out", path)
    return path


@pytest.fixture(scope="session")
def minimal_scene_path():
    """docs/examples/minimal_scene.json: 3 agents, 2 replans of 3 candidates x 10 steps."""
    return SOURCE_DIR / "docs" / "examples" / "minimal_scene.json"
