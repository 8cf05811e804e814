"""The controller leaves Python (issue 26): C99 code, a manifest and an FMI 2.0 FMU of one
flown configuration, and the compiled step flown in the 50 Hz loop (``fly --engine c``).

One job per module: :mod:`.contract` takes a built
:class:`~ifs_testbed.controllers.base.FlightController` apart into numbers and an I/O contract
(:class:`~.contract.ExportedController`); :mod:`.codegen` writes the C from it; :mod:`.fmu`
the FMU around the same C; :mod:`.compiler` finds the system
compiler and builds shared libraries; :mod:`.engine` loads the compiled step through ctypes and
flies it as the loop's sampled law; :mod:`.replay` is the bit comparison; :mod:`.write` is what
``ifs-testbed export`` writes. A configuration is built for export as a flight builds it by
``flight.exported_configuration``: the data flow runs flight → export, never back.

This module imports nothing heavy (the command line reads :data:`ENGINES` from names.py).
"""

from __future__ import annotations

from ..names import DEFAULT_ENGINE, ENGINES

__all__ = ["DEFAULT_ENGINE", "ENGINES"]
