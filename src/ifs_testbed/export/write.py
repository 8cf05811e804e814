"""What ``ifs-testbed export`` writes: the C pair, ``manifest.json`` and the FMU, in one folder.

``manifest.json`` is the header's contract, machine-readable::

    {"dt_s": 0.02, "inputs": [{"column": "pilot_elevator", "unit": "rad", "trim": 0.0,
     "description": ...}, ...], "outputs": [...], "functions": {...}, "state_size_bytes": ...,
     "configuration": {...}, "design_sha256": ..., "controller_sha256": ..., "files": {...},
     "versions": {...}}

Each input and output is named by its ``timeseries.csv`` column and has that column's unit, so
row k of any flight's time history, read in the manifest's input order, gives row k's commands.
"""

from __future__ import annotations

import hashlib
import json
import platform
import subprocess
from pathlib import Path
from typing import Any

from .. import __version__
from . import codegen, fmu
from .compiler import STRICT, compile_shared, require_compiler
from .contract import ExportedController

FUNCTIONS = {
    "state_size": "size_t ifs_controller_state_size(void)",
    "init": "void ifs_controller_init(ifs_controller_state *s)",
    "step": "void ifs_controller_step(ifs_controller_state *s, const double in[], double out[])",
    "reset": "void ifs_controller_reset(ifs_controller_state *s)",
}


def manifest(ec: ExportedController, files: dict[str, bytes], cc: str | None,
             state_size: int | None) -> dict[str, Any]:
    """The ``manifest.json`` content (module docstring)."""
    from ..provenance import library_versions

    return {
        "dt_s": ec.dt,
        "inputs": [s.to_dict() for s in ec.inputs],
        "outputs": [s.to_dict() for s in ec.outputs],
        "functions": FUNCTIONS,
        "state_size_bytes": state_size,
        "configuration": {k: v for k, v in ec.meta.items() if k != "design_sha256"},
        "design_sha256": ec.meta.get("design_sha256"),
        "controller_sha256": ec.sha256(),
        "fmu": {"fmi_version": "2.0", "kind": "co-simulation", "model_identifier": fmu.IDENTIFIER,
                "guid": fmu.guid(ec)},
        "files": {name: hashlib.sha256(data).hexdigest() for name, data in sorted(files.items())},
        "versions": {"ifs_testbed": __version__, "python": platform.python_version(),
                     "compiler": compiler_version(cc), "compile_flags": list(STRICT),
                     **library_versions()},
    }


def compiler_version(cc: str | None) -> str | None:
    """The first line of ``cc --version``, or None without a compiler."""
    if cc is None:
        return None
    proc = subprocess.run([cc, "--version"], capture_output=True, text=True, check=False)
    return (proc.stdout.strip().splitlines() or [cc])[0]


def write_export(ec: ExportedController, out: Path, with_fmu: bool = True) -> list[Path]:
    """Write ``ifs_controller.h``, ``ifs_controller.c``, ``ifs_controller.fmu`` (with
    ``with_fmu``) and ``manifest.json`` into the existing folder ``out``; the C is compiled
    once with :data:`~.compiler.STRICT` (warning-free or a one-line error) to measure the state
    size, the FMU's binary with the same flags."""
    from .engine import CompiledController

    cc = require_compiler("ifs-testbed export")
    sources = {f"{codegen.NAME}.h": codegen.header(ec), f"{codegen.NAME}.c": codegen.source(ec)}
    written = []
    for name, text in sources.items():
        (out / name).write_text(text)
        written.append(out / name)
    lib = compile_shared(sources, out / ".build" / "libifs_controller.so", cc)
    state_size = int(CompiledController(ec, lib).lib.ifs_controller_state_size())
    lib.unlink()
    lib.parent.rmdir()
    files = {name: text.encode() for name, text in sources.items()}
    if with_fmu:
        path = fmu.write_fmu(ec, out / f"{fmu.IDENTIFIER}.fmu", cc)
        files[path.name] = path.read_bytes()
        written.append(path)
    m = out / "manifest.json"
    m.write_text(json.dumps(manifest(ec, files, cc, state_size), indent=2) + "\n")
    return [*written, m]
