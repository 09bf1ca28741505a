"""Builds gridrl._core with the project's own CMake build (this directory, the checkout's root)
and packages it with the pure-Python files of python/gridrl/. Torch-free: the module needs
none of the learning."""

import os
import pathlib
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

SOURCE = pathlib.Path(__file__).resolve().parent
# setuptools' own build directory and metadata go under build/pip (build*/ is ignored by git),
# apart from a CMake build the checkout may already have in build/.
PIP_BUILD = "build/pip"


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build = pathlib.Path(self.build_temp).resolve() / "cmake"
        configure = ["cmake", "-S", str(SOURCE), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
                     "-DGRIDRL_PYTHON=ON", "-DGRIDRL_TESTS=OFF", "-DGRIDRL_WITH_TORCH=OFF",
                     f"-DPython3_EXECUTABLE={sys.executable}"]
        subprocess.run(configure, check=True)
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL", str(os.cpu_count() or 1))
        subprocess.run(["cmake", "--build", str(build), "--target", "gridrl_python", "-j", jobs],
                       check=True)
        built = next((build / "python" / "gridrl").glob("_core*.so"))
        target = pathlib.Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built, target)


(SOURCE / PIP_BUILD).mkdir(parents=True, exist_ok=True)
setup(packages=["gridrl"], package_dir={"gridrl": "python/gridrl"},
      ext_modules=[CMakeExtension("gridrl._core")], cmdclass={"build_ext": CMakeBuild},
      options={"build": {"build_base": PIP_BUILD}, "egg_info": {"egg_base": PIP_BUILD}})
