"""PEP 517 build backend: maturin's, plus cmake and libclang when a build with HiGHS needs them.

The package builds no C++ by default. With the cargo feature `milp` (greedy-milp and the MILP
backend: `MATURIN_PEP517_ARGS="--features milp" pip install ./python`), HiGHS, the LP and MILP
solver, is built from source with cmake, and its Rust bindings are generated with libclang.
Where neither is installed, the wheels `cmake` and `libclang` from PyPI are then added to the
build requirements, and the build is pointed at them. Tools found first, in order: `CMAKE` /
`LIBCLANG_PATH`, cmake on PATH and libclang where bindgen looks by itself, then the folder
`target/build-tools` that `cargo xtask` installs them into (so that both builds see the same
tools and HiGHS compiles once).
"""

import glob
import os
import shutil
import subprocess
from pathlib import Path

import maturin

ROOT = Path(__file__).resolve().parents[2]
TOOLS = ROOT / "target" / "build-tools"
LIBCLANG_DIRS = [
    "/usr/lib",
    "/usr/lib64",
    "/usr/local/lib",
    "/usr/lib/x86_64-linux-gnu",
    "/usr/lib/aarch64-linux-gnu",
    *glob.glob("/usr/lib/llvm*/lib"),
    *glob.glob("/usr/local/opt/llvm*/lib"),
    "/Library/Developer/CommandLineTools/usr/lib",
    "/opt/homebrew/opt/llvm/lib",
]


def _runs(program):
    try:
        return subprocess.run([program, "--version"], capture_output=True).returncode == 0
    except OSError:
        return False


def _has_libclang(folder):
    names = [p.name for p in Path(folder).glob("libclang*")] if Path(folder).is_dir() else []
    return any(
        (n.startswith("libclang.so") or n in ("libclang.dylib", "libclang.dll") or (n.startswith("libclang-") and n[9:10].isdigit()))
        and not n.startswith("libclang-cpp")
        for n in names
    )


def _cmake():
    """(found, path to set or None)."""
    if os.environ.get("CMAKE") and _runs(os.environ["CMAKE"]):
        return True, None
    if shutil.which("cmake") and _runs("cmake"):
        return True, None
    wheel = TOOLS / "cmake" / "data" / "bin" / "cmake"
    return (True, str(wheel)) if _runs(str(wheel)) else (False, None)


def _libclang():
    path = os.environ.get("LIBCLANG_PATH")
    if path and (_has_libclang(path) or (Path(path).is_file() and _has_libclang(Path(path).parent))):
        return True, None
    if any(_has_libclang(d) for d in LIBCLANG_DIRS):
        return True, None
    wheel = TOOLS / "clang" / "native"
    return (True, str(wheel)) if _has_libclang(wheel) else (False, None)


def _builds_highs(config_settings=None):
    """Whether this build has the `milp` feature, which builds HiGHS."""
    args = os.environ.get("MATURIN_PEP517_ARGS", "")
    if config_settings:
        args += " " + " ".join(str(v) for v in config_settings.values())
    return "milp" in args


def _missing(config_settings=None):
    if not _builds_highs(config_settings):
        return []
    return [name for name, (found, _) in (("cmake", _cmake()), ("libclang", _libclang())) if not found]


def _point_at_tools(config_settings=None):
    if not _builds_highs(config_settings):
        return
    found, path = _cmake()
    if path:
        os.environ["CMAKE"] = path
    elif not found:
        import cmake  # the build requirement added by get_requires_for_build_wheel

        os.environ["CMAKE"] = str(Path(cmake.CMAKE_BIN_DIR) / "cmake")
    found, path = _libclang()
    if path:
        os.environ["LIBCLANG_PATH"] = path
    elif not found:
        import clang  # the `libclang` wheel

        os.environ["LIBCLANG_PATH"] = str(Path(clang.__file__).parent / "native")


def get_requires_for_build_wheel(config_settings=None):
    return maturin.get_requires_for_build_wheel(config_settings) + _missing(config_settings)


def get_requires_for_build_editable(config_settings=None):
    return maturin.get_requires_for_build_editable(config_settings) + _missing(config_settings)


def get_requires_for_build_sdist(config_settings=None):
    return maturin.get_requires_for_build_sdist(config_settings)


def prepare_metadata_for_build_wheel(metadata_directory, config_settings=None):
    return maturin.prepare_metadata_for_build_wheel(metadata_directory, config_settings)


def prepare_metadata_for_build_editable(metadata_directory, config_settings=None):
    return maturin.prepare_metadata_for_build_editable(metadata_directory, config_settings)


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):
    _point_at_tools(config_settings)
    return maturin.build_wheel(wheel_directory, config_settings, metadata_directory)


def build_editable(wheel_directory, config_settings=None, metadata_directory=None):
    _point_at_tools(config_settings)
    return maturin.build_editable(wheel_directory, config_settings, metadata_directory)


def build_sdist(sdist_directory, config_settings=None):
    return maturin.build_sdist(sdist_directory, config_settings)
