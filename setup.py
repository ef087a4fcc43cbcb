"""The Python package `laxray` for pip: python/laxray (the pure-Python layer) plus its compiled
core laxray._core and the bundled FCN model, built by the project's own CMake build.

    pip install --no-build-isolation --no-index .

CMake configures and builds the core into setuptools' build folder (build/pip/...; minutes on
2 cores, once). LAXRAY_CMAKE_BUILD_DIR=<a configured build tree> reuses that tree instead (only
the module's target is brought up to date; the tests do this). The package folder is the one
CMake lays out in <build>/python/laxray (the same folder `cmake --install` installs).
"""
import os
import re
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = os.path.dirname(os.path.abspath(__file__))
# setuptools writes its build and egg-info folders under build/pip (made here: egg_info needs it)
os.makedirs(os.path.join(ROOT, "build", "pip"), exist_ok=True)


def project_version():
    # one version for the C++ library and the package: CMakeLists.txt's
    text = open(os.path.join(ROOT, "CMakeLists.txt"), encoding="utf-8").read()
    return re.search(r"project\(laxray VERSION ([0-9.]+)", text).group(1)


def run(command):
    print("setup.py:", " ".join(command), flush=True)
    subprocess.run(command, check=True)


class CMakeCore(Extension):
    """laxray._core, built by CMake rather than by setuptools' compiler."""

    def __init__(self):
        super().__init__("laxray._core", sources=[])


class CMakeBuild(build_ext):
    """Builds the core with CMake and copies the whole package folder into build_lib."""

    def build_extension(self, ext):
        build = os.environ.get("LAXRAY_CMAKE_BUILD_DIR") or os.path.abspath(
            os.path.join(self.build_temp, "cmake"))
        if not os.path.exists(os.path.join(build, "CMakeCache.txt")):
            run(["cmake", "-S", ROOT, "-B", build, "-DCMAKE_BUILD_TYPE=Release",
                 "-DPython3_EXECUTABLE=" + sys.executable, "-DLAXRAY_BENCHMARKS=OFF"])
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL", str(os.cpu_count() or 2))
        run(["cmake", "--build", build, "--target", "laxray_python", "-j", jobs])
        package = os.path.join(build, "python", "laxray")
        target = os.path.join(os.path.abspath(self.build_lib), "laxray")
        shutil.copytree(package, target, dirs_exist_ok=True,
                        ignore=shutil.ignore_patterns("__pycache__"))


setup(
    name="laxray",
    version=project_version(),
    description="Mechanical search on shelves: the LAX-RAY simulator, perception, policies and "
                "Table I as a library",
    license="see the repository",
    python_requires=">=3.9",
    install_requires=["numpy"],
    packages=["laxray"],
    package_dir={"": "python"},
    package_data={"laxray": ["*.pyi", "py.typed", "models/*"]},
    ext_modules=[CMakeCore()],
    cmdclass={"build_ext": CMakeBuild},
    options={"build": {"build_base": os.path.join(ROOT, "build", "pip")},
             "egg_info": {"egg_base": os.path.join(ROOT, "build", "pip")}},
    zip_safe=False,
)
