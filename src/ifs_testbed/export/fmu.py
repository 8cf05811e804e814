"""An FMI 2.0 co-simulation FMU around the exported C: ``modelDescription.xml``, the sources, and
a binary for this platform built with the system compiler.

Variables: one Real input per step input and one Real output per step output, named by their
``timeseries.csv`` columns, in the manifest's order (value references 0, 1, …, inputs first).
``fmi2DoStep(t, h)`` runs ``h / dt`` controller samples (h a whole multiple of the sample time)
on the inputs set at t; the outputs are then those of the last sample, held until the next step
(a sampled controller's zero-order hold): read after ``fmi2DoStep(t_k, dt)``, they are the
commands computed from the inputs of t_k. Before the first step they are their trim values. The
FMU state is the controller's state struct, so getting, setting and serializing it is supported.
The wrapper declares the FMI 2.0 types itself (no FMI headers needed) and allocates its instance
through the environment's ``allocateMemory``; the controller itself uses no heap.
"""

from __future__ import annotations

import platform
import uuid
import zipfile
from pathlib import Path
from xml.sax.saxutils import quoteattr

from .. import __version__
from . import codegen
from .compiler import compile_shared, require_compiler
from .contract import ExportedController, ExportError

IDENTIFIER = codegen.NAME
"""The FMU's ``modelIdentifier``: its binary's stem and the exported functions' prefix."""
WRAPPER = "ifs_fmi2.c"

UNITS = {  # unit → (BaseUnit exponents, factor)
    "m/s": ('m="1" s="-1"', 1.0), "m": ('m="1"', 1.0), "mm": ('m="1"', 1e-3),
    "rad": ('rad="1"', 1.0), "deg": ('rad="1"', 0.017453292519943295),
    "N": ('kg="1" m="1" s="-2"', 1.0),
}


def guid(ec: ExportedController) -> str:
    """A GUID from the controller's hash: the same numbers, the same GUID."""
    return "{" + str(uuid.UUID(ec.sha256()[:32])) + "}"


def platform_folder() -> tuple[str, str]:
    """(``binaries/`` folder name, shared-library suffix) of this platform, as FMI 2.0 names
    them; refuses a platform FMI 2.0 has no name for."""
    system, bits = platform.system(), "64" if platform.architecture()[0] == "64bit" else "32"
    names = {"Linux": ("linux", ".so"), "Darwin": ("darwin", ".dylib"),
             "Windows": ("win", ".dll")}
    if system not in names:
        raise ExportError(f"FMI 2.0 names no binaries folder for {system}")
    name, suffix = names[system]
    return name + bits, suffix


def model_description(ec: ExportedController) -> str:
    """``modelDescription.xml`` (FMI 2.0, co-simulation)."""
    units = sorted({s.unit for s in (*ec.inputs, *ec.outputs)})
    unknown = [u for u in units if u not in UNITS]
    if unknown:
        raise ExportError(f"no FMI unit definition for {', '.join(unknown)}")
    unit_xml = "\n".join(
        f'    <Unit name={quoteattr(u)}><BaseUnit {UNITS[u][0]} factor="{UNITS[u][1]!r}"/></Unit>'
        for u in units)
    variables = []
    for i, s in enumerate(ec.inputs):
        variables.append(
            f'    <ScalarVariable name={quoteattr(s.column)} valueReference="{i}" '
            f'causality="input" variability="continuous" description={quoteattr(s.description)}>'
            f'<Real unit={quoteattr(s.unit)} start="0.0"/></ScalarVariable>')
    n_in = len(ec.inputs)
    for j, s in enumerate(ec.outputs):
        variables.append(
            f'    <ScalarVariable name={quoteattr(s.column)} valueReference="{n_in + j}" '
            f'causality="output" variability="discrete" initial="calculated" '
            f'description={quoteattr(s.description)}>'
            f'<Real unit={quoteattr(s.unit)}/></ScalarVariable>')
    outputs = "\n".join(f'      <Unknown index="{n_in + j + 1}"/>' for j in range(len(ec.outputs)))
    meta = ec.meta
    description = (f"ifs-testbed controller: target {meta.get('target')}, feedforward "
                   f"{meta.get('feedforward')}, feedback {meta.get('feedback')}, sample time "
                   f"{codegen.num(ec.dt)} s")
    nl = "\n"
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="{IDENTIFIER}" guid="{guid(ec)}"
  description={quoteattr(description)} generationTool="ifs-testbed {__version__}"
  variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="{IDENTIFIER}" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="true"/>
  <UnitDefinitions>
{unit_xml}
  </UnitDefinitions>
  <DefaultExperiment startTime="0.0" stepSize="{codegen.num(ec.dt)}"/>
  <ModelVariables>
{nl.join(variables)}
  </ModelVariables>
  <ModelStructure>
    <Outputs>
{outputs}
    </Outputs>
    <InitialUnknowns>
{outputs}
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"""


def wrapper(ec: ExportedController) -> str:
    """The FMI 2.0 functions around ``ifs_controller_step`` (``ifs_fmi2.c``)."""
    start = ", ".join(codegen.num(s.trim) for s in ec.outputs)
    return (_WRAPPER_HEAD.replace("@GUID@", guid(ec)).replace("@START@", start)
            + _WRAPPER_STATE + _WRAPPER_STUBS)


def write_fmu(ec: ExportedController, path: Path, cc: str | None = None) -> Path:
    """Build the FMU at ``path`` (a ``.fmu`` zip): sources, model description, this platform's
    binary compiled with the system compiler."""
    cc = cc or require_compiler("an FMU's binary")
    folder, suffix = platform_folder()
    files = {f"{codegen.NAME}.h": codegen.header(ec), f"{codegen.NAME}.c": codegen.source(ec),
             WRAPPER: wrapper(ec)}
    build = path.parent / f".{path.stem}-build"
    lib = compile_shared(files, build / f"{IDENTIFIER}{suffix}", cc)
    tmp = path.with_suffix(".fmu.partial")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("modelDescription.xml", model_description(ec))
        for name, text in files.items():
            z.writestr(f"sources/{name}", text)
        z.write(lib, f"binaries/{folder}/{IDENTIFIER}{suffix}")
    tmp.replace(path)
    lib.unlink()
    build.rmdir()
    return path


_WRAPPER_HEAD = r"""/* ifs_fmi2.c: FMI 2.0 co-simulation around ifs_controller_step (generated). */
#include <stddef.h>
#include <string.h>
#include <math.h>
#include "ifs_controller.h"

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef enum { fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime,
               fmi2Terminated } fmi2StatusKind;
typedef struct {
    void (*logger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

#define NI IFS_CONTROLLER_N_INPUTS
#define NO IFS_CONTROLLER_N_OUTPUTS
#define GUID "@GUID@"

static const double OUT_START[NO] = {@START@};

typedef struct {
    ifs_controller_state state;
    double in[NI];
    double out[NO];
    double time;
    fmi2CallbackFunctions cb;
} instance;

static void say(instance *m, fmi2Status status, const char *message)
{
    if (m->cb.logger) m->cb.logger(m->cb.componentEnvironment, "ifs_controller", status,
                                   status == fmi2OK ? "logAll" : "logStatusError", "%s", message);
}

static void to_start(instance *m)
{
    int i;
    ifs_controller_init(&m->state);
    for (i = 0; i < NI; ++i) m->in[i] = 0.0;
    for (i = 0; i < NO; ++i) m->out[i] = OUT_START[i];
    m->time = 0.0;
}

const char *fmi2GetTypesPlatform(void) { return "default"; }
const char *fmi2GetVersion(void) { return "2.0"; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                              fmi2String location, const fmi2CallbackFunctions *cb,
                              fmi2Boolean visible, fmi2Boolean logging)
{
    instance *m;
    (void)name; (void)location; (void)visible; (void)logging;
    if (!cb || !cb->allocateMemory || !cb->freeMemory || type != fmi2CoSimulation) return NULL;
    if (!guid || strcmp(guid, GUID) != 0) {
        if (cb->logger) cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError",
                                   "%s", "the GUID is not this FMU's");
        return NULL;
    }
    m = (instance *)cb->allocateMemory(1, sizeof(instance));
    if (!m) return NULL;
    m->cb = *cb;
    to_start(m);
    return m;
}

void fmi2FreeInstance(fmi2Component c)
{
    instance *m = (instance *)c;
    if (m) m->cb.freeMemory(m);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    (void)toleranceDefined; (void)tolerance; (void)stopTimeDefined; (void)stopTime;
    ((instance *)c)->time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) { to_start((instance *)c); return fmi2OK; }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[])
{
    (void)c; (void)on; (void)n; (void)cat;
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[])
{
    instance *m = (instance *)c;
    size_t i;
    for (i = 0; i < n; ++i) {
        if (vr[i] < NI) v[i] = m->in[vr[i]];
        else if (vr[i] < NI + NO) v[i] = m->out[vr[i] - NI];
        else { say(m, fmi2Error, "unknown value reference"); return fmi2Error; }
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                       const fmi2Real v[])
{
    instance *m = (instance *)c;
    size_t i;
    for (i = 0; i < n; ++i) {
        if (vr[i] >= NI) { say(m, fmi2Error, "only inputs can be set"); return fmi2Error; }
        m->in[vr[i]] = v[i];
    }
    return fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noPrior)
{
    instance *m = (instance *)c;
    double samples = h / IFS_CONTROLLER_DT_S;
    long k, n = (long)floor(samples + 0.5);
    (void)noPrior;
    if (n < 1 || fabs(samples - (double)n) > 1e-6) {
        say(m, fmi2Error, "the communication step must be a whole multiple of the sample time");
        return fmi2Error;
    }
    for (k = 0; k < n; ++k) ifs_controller_step(&m->state, m->in, m->out);
    m->time = t + h;
    return fmi2OK;
}
"""

_WRAPPER_STATE = r"""
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s)
{
    instance *m = (instance *)c;
    if (!*s) *s = m->cb.allocateMemory(1, sizeof(instance));
    if (!*s) return fmi2Error;
    memcpy(*s, m, sizeof(instance));
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s)
{
    instance *m = (instance *)c;
    fmi2CallbackFunctions cb = m->cb;
    if (!s) return fmi2Error;
    memcpy(m, s, sizeof(instance));
    m->cb = cb;
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s)
{
    instance *m = (instance *)c;
    if (s && *s) { m->cb.freeMemory(*s); *s = NULL; }
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *size)
{
    (void)c; (void)s;
    *size = sizeof(instance);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte bytes[], size_t size)
{
    (void)c;
    if (size < sizeof(instance)) return fmi2Error;
    memcpy(bytes, s, sizeof(instance));
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size,
                                   fmi2FMUstate *s)
{
    instance *m = (instance *)c;
    if (size < sizeof(instance)) return fmi2Error;
    if (!*s) *s = m->cb.allocateMemory(1, sizeof(instance));
    if (!*s) return fmi2Error;
    memcpy(*s, bytes, sizeof(instance));
    ((instance *)*s)->cb = m->cb;
    return fmi2OK;
}
"""

_WRAPPER_STUBS = r"""
static fmi2Status none(fmi2Component c, const char *what)
{
    say((instance *)c, fmi2Error, what);
    return fmi2Error;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          fmi2Integer v[])
{ (void)vr; (void)v; return n ? none(c, "this FMU has no Integer variable") : fmi2OK; }
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          fmi2Boolean v[])
{ (void)vr; (void)v; return n ? none(c, "this FMU has no Boolean variable") : fmi2OK; }
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                         fmi2String v[])
{ (void)vr; (void)v; return n ? none(c, "this FMU has no String variable") : fmi2OK; }
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          const fmi2Integer v[])
{ (void)vr; (void)v; return n ? none(c, "this FMU has no Integer variable") : fmi2OK; }
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          const fmi2Boolean v[])
{ (void)vr; (void)v; return n ? none(c, "this FMU has no Boolean variable") : fmi2OK; }
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                         const fmi2String v[])
{ (void)vr; (void)v; return n ? none(c, "this FMU has no String variable") : fmi2OK; }
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz,
                                        const fmi2Real du[], fmi2Real dz[])
{
    (void)u; (void)nu; (void)z; (void)nz; (void)du; (void)dz;
    return none(c, "no directional derivatives");
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer order[], const fmi2Real v[])
{
    (void)vr; (void)n; (void)order; (void)v;
    return none(c, "no input derivatives (a sampled controller)");
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                        const fmi2Integer order[], fmi2Real v[])
{
    (void)vr; (void)n; (void)order; (void)v;
    return none(c, "no output derivatives (a sampled controller)");
}
fmi2Status fmi2CancelStep(fmi2Component c) { return none(c, "steps are not asynchronous"); }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v)
{ (void)s; (void)v; return none(c, "steps are not asynchronous"); }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v)
{
    if (s == fmi2LastSuccessfulTime) { *v = ((instance *)c)->time; return fmi2OK; }
    return none(c, "steps are not asynchronous");
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v)
{ (void)s; (void)v; return none(c, "steps are not asynchronous"); }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v)
{
    if (s == fmi2Terminated) { *v = 0; return fmi2OK; }
    return none(c, "steps are not asynchronous");
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v)
{ (void)s; (void)v; return none(c, "steps are not asynchronous"); }
"""
