"""`pip install .`: builds apx's CMake targets `_apx` (the Python module) and `apx` (the CLI) and
puts both into the package. The version is the file VERSION's (its one source).

APX_CMAKE_BUILD_DIR names a CMake build folder to build in (tools/build.sh's `build/`, so that an
install after the build compiles nothing again); without it, a folder under setuptools' own
build folder, configured Release without the tests. APX_CMAKE_ARGS adds configure arguments.
"""
import os
import pathlib
import shlex
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).resolve().parent


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build_dir = pathlib.Path(os.environ.get("APX_CMAKE_BUILD_DIR") or pathlib.Path(self.build_temp) / "cmake").resolve()
        if not (build_dir / "CMakeCache.txt").exists():
            configure = ["cmake", "-S", str(ROOT), "-B", str(build_dir), "-DCMAKE_BUILD_TYPE=Release",
                         "-DBUILD_TESTING=OFF", f"-DPython3_EXECUTABLE={sys.executable}"]
            subprocess.run(configure + shlex.split(os.environ.get("APX_CMAKE_ARGS", "")), check=True)
        jobs = str(os.cpu_count() or 1)
        subprocess.run(["cmake", "--build", str(build_dir), "--target", "_apx", "apx", "-j", jobs], check=True)
        modules = sorted((build_dir / "python" / "apx").glob("_apx*.so"))
        if len(modules) != 1:
            raise RuntimeError(f"expected one _apx module in {build_dir / 'python' / 'apx'}, found {modules}")
        target = pathlib.Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(modules[0], target)
        # the CLI beside the package: the `apx` entry point runs it (apx/_cli.py)
        (target.parent / "bin").mkdir(exist_ok=True)
        shutil.copy2(build_dir / "apx", target.parent / "bin" / "apx")


(ROOT / "build" / "setuptools").mkdir(parents=True, exist_ok=True)  # egg_info needs it to exist
setup(
    version=(ROOT / "VERSION").read_text().strip(),
    ext_modules=[CMakeExtension("apx._apx")],
    cmdclass={"build_ext": CMakeBuild},
    # setuptools' intermediate folders inside the CMake build folder, not beside the sources
    options={"build": {"build_base": "build/setuptools"}, "egg_info": {"egg_base": "build/setuptools"}},
    zip_safe=False,
)
