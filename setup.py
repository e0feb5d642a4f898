"""pip path of the Python module (docs/python.md): ``pip install --no-build-isolation .``

The extension is built by CMake, not by setuptools: in the build folder
``$HINDSIGHT_BUILD_DIR`` (default ``build/default``), with
``cmake --build <dir> --target hindsight_python`` when that folder is
configured, else after ``cmake --preset default``. The wheel then holds
python/hindsight/*.py and the built ``_hindsight`` extension. Offline: it
needs only Debian's setuptools and wheel (hence --no-build-isolation).
"""

import os
import re
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent
BUILD_DIR = Path(os.environ.get("HINDSIGHT_BUILD_DIR", ROOT / "build" / "default")).resolve()
# setuptools' own scratch folders, under the ignored build/ and apart per CMake build.
SCRATCH = ROOT / "build" / "python-setuptools" / BUILD_DIR.name


def project_version() -> str:
    text = (ROOT / "CMakeLists.txt").read_text()
    return re.search(r"project\(hindsight VERSION (\S+)", text).group(1)


class CMakeBuild(build_ext):
    """Builds the extension with the project's CMake build and copies it in."""

    def build_extension(self, ext):
        def run(*cmd):
            print("+", " ".join(map(str, cmd)), flush=True)
            subprocess.run(list(map(str, cmd)), cwd=ROOT, check=True)

        if not (BUILD_DIR / "CMakeCache.txt").exists():
            if BUILD_DIR != ROOT / "build" / "default":
                sys.exit(f"{BUILD_DIR}: not a configured CMake build (HINDSIGHT_BUILD_DIR)")
            python = getattr(sys, "_base_executable", sys.executable)
            run("cmake", "--preset", "default", f"-DPython3_EXECUTABLE={python}")
        run("cmake", "--build", BUILD_DIR, "--target", "hindsight_python")
        built = BUILD_DIR / "python" / "hindsight" / ("_hindsight" + sysconfig.get_config_var("EXT_SUFFIX"))
        if not built.exists():
            sys.exit(
                f"{built} was not built: {BUILD_DIR} builds the module for another Python "
                f"(see Python3_EXECUTABLE in its CMakeCache.txt) than {sys.executable}"
            )
        target = Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built, target)


SCRATCH.mkdir(parents=True, exist_ok=True)
setup(
    name="hindsight",
    version=project_version(),
    description="System-level prediction failures by regret (Not All Errors Are Made Equal, CoRL 2024)",
    long_description=(ROOT / "docs" / "python.md").read_text(encoding="utf-8"),
    long_description_content_type="text/markdown",
    python_requires=">=3.9",
    install_requires=["numpy"],
    packages=["hindsight"],
    package_dir={"hindsight": "python/hindsight"},
    ext_modules=[Extension("hindsight._hindsight", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    options={"build": {"build_base": str(SCRATCH)}, "egg_info": {"egg_base": str(SCRATCH)}},
    zip_safe=False,
)
