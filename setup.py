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
    """Builds the `asperity_python` target in the release preset's folder, then copies it.

    The folder is `build/`, the one `make python` builds: a pip install after `make python`
    rebuilds nothing, and a later `make python` reuses what pip built.
    """

    def build_extension(self, ext):
        # The module is built for Debian's python3 (python/CMakeLists.txt pins it): a venv
        # made from it is the same interpreter; any other would get an extension it cannot load.
        debian = os.path.realpath("/usr/bin/python3")
        if os.path.realpath(sys.executable) != debian:
            sys.exit("asperity: pip runs %s, but the module is built for Debian's %s; make the "
                     "venv with /usr/bin/python3 -m venv --system-site-packages .venv"
                     % (os.path.realpath(sys.executable), debian))
        subprocess.check_call(["cmake", "--preset", "release"], cwd=ROOT)
        jobs = os.environ.get("JOBS", "2")
        subprocess.check_call(["cmake", "--build", "--preset", "release", "-j", jobs,
                               "--target", "asperity_python"], cwd=ROOT)
        built = os.path.join(ROOT, "build", "python", "asperity", os.path.basename(
            self.get_ext_fullpath(ext.name)))
        target = self.get_ext_fullpath(ext.name)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        shutil.copyfile(built, target)


setup(ext_modules=[Extension("asperity._asperity", sources=[])],
      cmdclass={"build_ext": CMakeBuild})
