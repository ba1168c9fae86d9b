"""Builds the asperity extension with the project's CMake (pybind11 from Debian).

Used by `pip install --no-build-isolation .`; everything else is in pyproject.toml.
"""

import os
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = os.path.dirname(os.path.abspath(__file__))


class CMakeBuild(build_ext):
    """Configures and builds the `asperity_python` target, then copies the module."""

    def build_extension(self, ext):
        build = os.path.join(ROOT, "build-pip")
        subprocess.check_call([
            "cmake", "-S", ROOT, "-B", build, "-DCMAKE_BUILD_TYPE=Release",
            "-DASPERITY_BUILD_PYTHON=ON", "-DASPERITY_BUILD_TESTS=OFF",
            "-DASPERITY_BUILD_BENCHMARKS=OFF", f"-DPython3_EXECUTABLE={sys.executable}",
        ])
        jobs = os.environ.get("JOBS", "2")
        subprocess.check_call(["cmake", "--build", build, "-j", jobs, "--target",
                               "asperity_python"])
        built = os.path.join(build, "python", "asperity", os.path.basename(
            self.get_ext_fullpath(ext.name)))
        target = self.get_ext_fullpath(ext.name)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        shutil.copyfile(built, target)


setup(ext_modules=[Extension("asperity._asperity", sources=[])],
      cmdclass={"build_ext": CMakeBuild})
