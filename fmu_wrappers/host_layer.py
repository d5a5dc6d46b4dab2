"""The FMU's C layer: what lets a host without Python (a C/C++ simulator) run a skisnow FMU.

pythonfmu's binary needs libpython already loaded, hands Exudyn's callbacks
into Python a lock nobody releases, and finalizes Python when it is unloaded.
``install`` compiles the layer in ``c_layer/`` (``python_runtime.c`` plus
``fmi2_layer.c`` or ``fmi3_layer.c``) with the system's C compiler into
``binaries/<platform>/<modelIdentifier>.so``, renames pythonfmu's binary to
``<modelIdentifier>.pythonfmu.so`` beside it, and records the building Python
in ``resources/skisnow_python.txt`` (the runtime the layer loads; see
docs/fmu.md, "Use it from a C/C++ simulator").  Linux x86-64 only (the
platform pythonfmu ships binaries for and this is tested on); the Windows
binary is left as pythonfmu built it.
"""
from __future__ import annotations

import os
import platform
import shutil
import site
import subprocess
import sys
import sysconfig
import tempfile
import zipfile
from importlib import metadata
from pathlib import Path

SOURCES = Path(__file__).resolve().parent / "c_layer"
RUNTIME_FILE = "resources/skisnow_python.txt"
PLATFORM_FOLDER = {2: "binaries/linux64", 3: "binaries/x86_64-linux"}
ORIGINAL_SUFFIX = ".pythonfmu.so"


def supported() -> bool:
    """True where the layer is built: Linux on x86-64."""
    return sys.platform.startswith("linux") and platform.machine() in ("x86_64", "AMD64")


def find_compiler() -> str:
    """The C compiler: ``$CC``, else ``cc``, ``gcc`` or ``clang`` on the PATH; ``FileNotFoundError`` if none."""
    for name in ([os.environ["CC"]] if os.environ.get("CC") else []) + ["cc", "gcc", "clang"]:
        path = shutil.which(name)
        if path:
            return path
    raise FileNotFoundError("no C compiler found ($CC, cc, gcc, clang): install one (e.g. 'apt install gcc') or "
                            "build with --no-c-layer for FMUs that run only in Python-based hosts (fmpy, libcosimpy)")


def fmi_headers() -> Path:
    """The FMI 2.0/3.0 C headers that fmpy ships."""
    import fmpy
    return Path(fmpy.__file__).resolve().parent / "c-code"


def python_library() -> str:
    """Path of the running Python's shared library (libpython3.X.so), "" if it has none."""
    version = f"{sys.version_info.major}.{sys.version_info.minor}"
    names = [sysconfig.get_config_var(k) for k in ("INSTSONAME", "LDLIBRARY")]
    names += [f"libpython{version}.so.1.0", f"libpython{version}.so"]
    folders = [sysconfig.get_config_var(k) for k in ("LIBDIR", "LIBPL")] + [os.path.join(sys.base_prefix, "lib")]
    multiarch = sysconfig.get_config_var("MULTIARCH")
    if multiarch:
        folders.append(os.path.join("/usr/lib", multiarch))
    for folder in filter(None, folders):
        for name in filter(None, names):
            path = os.path.join(folder, name)
            if name.endswith((".so", ".so.1.0")) and os.path.isfile(path):
                return path
    return ""


def runtime_record(model_identifier: str, packages: tuple[str, ...]) -> dict[str, object]:
    """What ``resources/skisnow_python.txt`` records: this Python and the packages the FMU imports."""
    versions = []
    for package in packages:
        try:
            versions.append(f"{package} {metadata.version(package)}")
        except metadata.PackageNotFoundError:
            versions.append(package)
    return {"model": model_identifier, "version": f"{sys.version_info.major}.{sys.version_info.minor}",
            "packages": ", ".join(versions), "library": python_library(), "executable": sys.executable,
            "site": [p for p in site.getsitepackages() if os.path.isdir(p)]}


def runtime_text(record: dict[str, object]) -> str:
    lines = ["# The Python runtime that this FMU's binary loads in a host without Python",
             "# (docs/fmu.md, 'Use it from a C/C++ simulator'); SKISNOW_PYTHON_LIB and SKISNOW_PYTHON",
             "# override library and executable."]
    for key, value in record.items():
        for item in (value if isinstance(value, list) else [value]):
            lines.append(f"{key}={item}")
    return "\n".join(lines) + "\n"


def read_runtime_text(text: str) -> dict[str, object]:
    """Inverse of ``runtime_text`` (``site`` as a list)."""
    record: dict[str, object] = {"site": []}
    for line in text.splitlines():
        if line.startswith("#") or "=" not in line:
            continue
        key, _, value = line.partition("=")
        if key == "site":
            record["site"].append(value)
        else:
            record[key] = value
    return record


#: the layers compiled in this process, by what went into them (the layer does not depend on the
#: model: building every FMU of the catalog compiles it once per FMI version)
_COMPILED: dict[tuple, bytes] = {}


def compile_layer(fmi_version: int, target: Path) -> Path:
    """Compile the C layer for FMI ``fmi_version`` into the shared library ``target`` (once per
    process for the same compiler, sources and headers; later calls copy that library)."""
    compiler = find_compiler()
    sources = [SOURCES / "python_runtime.c", SOURCES / f"fmi{fmi_version}_layer.c"]
    inputs = [*sources, SOURCES / "python_runtime.h"]
    key = (fmi_version, compiler, str(fmi_headers()), tuple(path.read_bytes() for path in inputs))
    if key in _COMPILED:
        Path(target).write_bytes(_COMPILED[key])
        return target
    command = [compiler, "-std=c99", "-O2", "-shared", "-fPIC", "-fvisibility=hidden", f"-I{fmi_headers()}",
               f"-I{SOURCES}", "-o", str(target), *map(str, sources), "-ldl", "-lpthread", "-lm",
               "-Wl,-z,nodelete"]
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        errors = [ln.strip() for ln in done.stderr.splitlines() if "error" in ln.lower()] or done.stderr.split("\n")
        first = errors[0].strip() if errors and errors[0].strip() else f"exit code {done.returncode}, no message"
        raise ValueError(f"compiling the FMU's C layer with {compiler} failed ({first}); set CC to a working C "
                         "compiler, or pass --no-c-layer to build FMUs for Python-based hosts only")
    _COMPILED[key] = Path(target).read_bytes()
    return target


def install(fmu: Path, model_identifier: str, fmi_version: int, packages: tuple[str, ...]) -> None:
    """Put the C layer in front of pythonfmu's Linux binary in the FMU file ``fmu`` (rewritten in place)."""
    folder = PLATFORM_FOLDER[fmi_version]
    binary = f"{folder}/{model_identifier}.so"
    with tempfile.TemporaryDirectory(prefix="skisnow_layer_") as tmp:
        layer = compile_layer(fmi_version, Path(tmp) / f"{model_identifier}.so")
        rewritten = Path(tmp) / fmu.name
        with zipfile.ZipFile(fmu) as old, zipfile.ZipFile(rewritten, "w", zipfile.ZIP_DEFLATED) as new:
            names = old.namelist()
            if binary not in names:
                raise RuntimeError(f"{fmu.name} has no {binary} to wrap")
            for info in old.infolist():
                data = old.read(info)
                if info.filename == binary:
                    info.filename = f"{folder}/{model_identifier}{ORIGINAL_SUFFIX}"
                new.writestr(info, data)
            new.write(layer, binary)
            new.writestr(RUNTIME_FILE, runtime_text(runtime_record(model_identifier, packages)))
        shutil.copyfile(rewritten, fmu)
