"""The two install paths of docs/python.md, each into a temporary folder, offline."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import SOURCE_DIR

BUILD_DIR = os.environ.get("HINDSIGHT_BUILD_DIR")
PYTHON = os.environ.get("HINDSIGHT_PYTHON", sys.executable)

pytestmark = pytest.mark.skipif(not BUILD_DIR, reason="HINDSIGHT_BUILD_DIR is not set (run by CTest)")

# Imports hindsight, scores a scene built on the spot, says where it came from.
PROBE = """
import hindsight, numpy
print(hindsight.__file__)
print(hindsight.__version__, hindsight.grm(numpy.array([1.0, 2.0]), 0))
"""


def clean_env():
    """The environment without the build tree on PYTHONPATH."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
    return env


def run(cmd, **kwargs):
    env = kwargs.pop("env", clean_env())
    done = subprocess.run(list(map(str, cmd)), capture_output=True, text=True, env=env, **kwargs)
    assert done.returncode == 0, f"{' '.join(map(str, cmd))}:\n{done.stdout}\n{done.stderr}"
    return done.stdout


def test_pip_install_into_a_venv(tmp_path):
    """python3 -m venv --system-site-packages .venv && .venv/bin/pip install --no-build-isolation ."""
    venv = tmp_path / "venv"
    run([PYTHON, "-m", "venv", "--system-site-packages", venv])
    env = clean_env()
    env["HINDSIGHT_BUILD_DIR"] = BUILD_DIR  # the build under test, not build/default
    pip = [venv / "bin" / "pip", "install", "--no-build-isolation", "--no-index", SOURCE_DIR]
    run(pip, env=env, cwd=tmp_path)
    where, numbers = run([venv / "bin" / "python", "-c", PROBE], cwd=tmp_path).splitlines()
    assert Path(where).is_relative_to(venv), where
    version, grm = numbers.split()
    assert float(grm) == pytest.approx(0.4621171572600098)
    probe = "import importlib.metadata as m; print(m.version('hindsight'))"
    metadata = run([venv / "bin" / "python", "-c", probe])
    assert metadata.strip() == version


def test_cmake_install_component_python(tmp_path):
    """cmake --install <build> --component python, under DESTDIR."""
    env = clean_env()
    env["DESTDIR"] = str(tmp_path / "root")
    run(["cmake", "--install", BUILD_DIR, "--component", "python"], env=env)
    platlib = run([PYTHON, "-c", "import sysconfig; print(sysconfig.get_path('platlib'))"]).strip()
    installed = tmp_path / "root" / platlib.lstrip("/")
    names = sorted(p.name for p in (installed / "hindsight").iterdir())
    assert "__init__.py" in names and any(n.startswith("_hindsight.") for n in names), names
    env = clean_env()
    env["PYTHONPATH"] = str(installed)
    where = run([PYTHON, "-c", PROBE], env=env, cwd=tmp_path).splitlines()[0]
    assert Path(where).is_relative_to(installed), where
