import os
import pathlib

import apx

pytest_plugins = ["apx.pytest_plugin"]

# ctest runs this suite against the package pip installed (tests/CMakeLists.txt): make sure the
# apx imported is that one, not a source tree's
_installed = os.environ.get("APX_EXPECT_INSTALLED")
if _installed and not pathlib.Path(apx.__file__).resolve().is_relative_to(pathlib.Path(_installed).resolve()):
    raise RuntimeError(f"apx was imported from {apx.__file__}, not from the installed package under {_installed}")
