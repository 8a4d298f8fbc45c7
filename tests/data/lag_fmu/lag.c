/* A minimal FMI 2.0 Co-Simulation FMU written by hand in C, with no code from this project:
 * a first-order lag  tau dy/dt = k u - y  solved exactly over each step, plus an Integer
 * output (steps taken) and a Boolean output (y > 0). The test suite compiles it with `cc` to
 * check `rotorfmu verify` on an FMU built by another tool (tests/test_verify.py,
 * rotorfmu/tests/verify.rs). Compile-time switches build deliberately broken variants:
 *   -DOMIT_CANCEL_STEP     leaves out fmi2CancelStep (a missing symbol)
 *   -DCRASH_ON_EARLY_STEP  dereferences NULL when fmi2DoStep comes before initialisation
 *   -DHANG_ON_NEGATIVE_STEP loops forever in fmi2DoStep with h < 0
 * The FMI 2.0 types are declared here (fmi2TypesPlatform.h / fmi2FunctionTypes.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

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
typedef enum { fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated } fmi2StatusKind;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
typedef void *(*fmi2CallbackAllocateMemory)(size_t, size_t);
typedef void (*fmi2CallbackFreeMemory)(void *);
typedef void (*fmi2StepFinished)(fmi2ComponentEnvironment, fmi2Status);
typedef struct {
    const fmi2CallbackLogger logger;
    const fmi2CallbackAllocateMemory allocateMemory;
    const fmi2CallbackFreeMemory freeMemory;
    const fmi2StepFinished stepFinished;
    const fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

#define EXPORT __attribute__((visibility("default")))
#define GUID "{8c4e810f-3df3-4a00-8276-176fa3c9f000}"

/* Value references: Real 0 k, 1 tau, 2 y0, 3 u, 4 y; Integer 0 steps; Boolean 0 positive. */
enum { VR_K, VR_TAU, VR_Y0, VR_U, VR_Y, N_REAL };
enum { INSTANTIATED, INIT_MODE, STEP_COMPLETE, TERMINATED };

typedef struct {
    double real[N_REAL];
    int steps;
    double time;
} Values;

typedef struct {
    int state;
    Values v;
    const fmi2CallbackFunctions *cb;
    char name[64];
} Lag;

static void say(Lag *m, fmi2Status s, const char *msg) {
    if (m->cb && m->cb->logger) m->cb->logger(m->cb->componentEnvironment, m->name, s, "logStatusError", "%s", msg);
}

static fmi2Status refuse(Lag *m, const char *msg) {
    say(m, fmi2Error, msg);
    return fmi2Error;
}

EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char *fmi2GetVersion(void) { return "2.0"; }
/* The one category it logs under; any other is an illegal argument. */
EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[]) {
    (void)on;
    for (size_t i = 0; i < n; i++)
        if (!cat || !cat[i] || strcmp(cat[i], "logStatusError") != 0) return refuse(c, "fmi2SetDebugLogging: unknown log category");
    return fmi2OK;
}

/* The values fmi2Instantiate (and fmi2Reset) start from. */
static void start_values(Lag *m) {
    memset(&m->v, 0, sizeof m->v);
    m->v.real[VR_K] = 2.0;
    m->v.real[VR_TAU] = 0.1;
    m->v.real[VR_Y0] = 0.5;
    m->v.real[VR_U] = 1.0;
    m->state = INSTANTIATED;
}

EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                                     const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    (void)resources; (void)visible; (void)logging;
    if (type != fmi2CoSimulation || !guid || strcmp(guid, GUID) != 0) return NULL;
    Lag *m = calloc(1, sizeof(Lag));
    if (!m) return NULL;
    m->cb = cb;
    strncpy(m->name, name ? name : "lag", sizeof m->name - 1);
    start_values(m);
    return m;
}

EXPORT void fmi2FreeInstance(fmi2Component c) { free(c); }

EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDef, fmi2Real tol, fmi2Real start, fmi2Boolean stopDef, fmi2Real stop) {
    Lag *m = c;
    (void)tolDef; (void)tol; (void)stopDef; (void)stop;
    if (m->state != INSTANTIATED) return refuse(m, "fmi2SetupExperiment: illegal call");
    m->v.time = start;
    return fmi2OK;
}

EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    Lag *m = c;
    if (m->state != INSTANTIATED) return refuse(m, "fmi2EnterInitializationMode: illegal call");
    m->state = INIT_MODE;
    return fmi2OK;
}

EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Lag *m = c;
    if (m->state != INIT_MODE) return refuse(m, "fmi2ExitInitializationMode: illegal call");
    if (!(m->v.real[VR_TAU] > 0)) return refuse(m, "tau must be > 0");
    m->v.real[VR_Y] = m->v.real[VR_Y0];
    m->state = STEP_COMPLETE;
    return fmi2OK;
}

EXPORT fmi2Status fmi2Terminate(fmi2Component c) { ((Lag *)c)->state = TERMINATED; return fmi2OK; }
EXPORT fmi2Status fmi2Reset(fmi2Component c) { start_values(c); return fmi2OK; }

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
    Lag *m = c;
    if (m->state == INSTANTIATED) return refuse(m, "fmi2GetReal: illegal call");
    if (m->state == INIT_MODE) m->v.real[VR_Y] = m->v.real[VR_Y0];
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= N_REAL) return refuse(m, "fmi2GetReal: unknown value reference");
        value[i] = m->v.real[vr[i]];
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer value[]) {
    Lag *m = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != 0) return refuse(m, "fmi2GetInteger: unknown value reference");
        value[i] = m->v.steps;
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean value[]) {
    Lag *m = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != 0) return refuse(m, "fmi2GetBoolean: unknown value reference");
        value[i] = m->v.real[VR_Y] > 0;
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String value[]) {
    (void)vr; (void)value;
    return n == 0 ? fmi2OK : refuse(c, "fmi2GetString: no String variables");
}

EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {
    Lag *m = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] > VR_U) return refuse(m, "fmi2SetReal: unknown or read-only value reference");
        if (vr[i] != VR_U && m->state != INSTANTIATED && m->state != INIT_MODE) return refuse(m, "fmi2SetReal: parameters are fixed");
        m->v.real[vr[i]] = value[i];
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer value[]) {
    (void)vr; (void)value;
    return n == 0 ? fmi2OK : refuse(c, "fmi2SetInteger: no settable Integer variables");
}

EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean value[]) {
    (void)vr; (void)value;
    return n == 0 ? fmi2OK : refuse(c, "fmi2SetBoolean: no settable Boolean variables");
}

EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String value[]) {
    (void)vr; (void)value;
    return n == 0 ? fmi2OK : refuse(c, "fmi2SetString: no String variables");
}

EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) {
    Values *copy = *s ? *s : malloc(sizeof(Values));
    if (!copy) return fmi2Error;
    *copy = ((Lag *)c)->v;
    *s = copy;
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) {
    if (!s) return refuse(c, "fmi2SetFMUstate: NULL state");
    ((Lag *)c)->v = *(Values *)s;
    return fmi2OK;
}

EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) {
    (void)c;
    free(*s);
    *s = NULL;
    return fmi2OK;
}

EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *size) {
    (void)c; (void)s;
    *size = sizeof(Values);
    return fmi2OK;
}

EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte data[], size_t size) {
    if (size != sizeof(Values)) return refuse(c, "fmi2SerializeFMUstate: wrong size");
    memcpy(data, s, sizeof(Values));
    return fmi2OK;
}

EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte data[], size_t size, fmi2FMUstate *s) {
    if (size != sizeof(Values)) return refuse(c, "fmi2DeSerializeFMUstate: wrong size");
    Values *copy = malloc(sizeof(Values));
    if (!copy) return fmi2Error;
    memcpy(copy, data, sizeof(Values));
    *s = copy;
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu, const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real dz[]) {
    (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)dz;
    return refuse(c, "fmi2GetDirectionalDerivative: not provided");
}

EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr; (void)n; (void)order; (void)value;
    return refuse(c, "fmi2SetRealInputDerivatives: cannot interpolate inputs");
}

EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer order[], fmi2Real value[]) {
    (void)vr; (void)n; (void)order; (void)value;
    return refuse(c, "fmi2GetRealOutputDerivatives: not provided");
}

EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior) {
    Lag *m = c;
    (void)noSetPrior;
#ifdef CRASH_ON_EARLY_STEP
    if (m->state != STEP_COMPLETE) {
        volatile int *nothing = NULL;
        *nothing = 1;
    }
#endif
    if (m->state != STEP_COMPLETE) return refuse(m, "fmi2DoStep: illegal call");
#ifdef HANG_ON_NEGATIVE_STEP
    while (h < 0) {
        __asm__ volatile("");
    }
#endif
    if (!(h > 0)) return refuse(m, "fmi2DoStep: the step size must be > 0");
    if (fabs(t - m->v.time) > 1e-9 * (1 + fabs(t))) return refuse(m, "fmi2DoStep: wrong communication point");
    double *r = m->v.real;
    double target = r[VR_K] * r[VR_U];
    r[VR_Y] = target + (r[VR_Y] - target) * exp(-h / r[VR_TAU]);
    m->v.time = t + h;
    m->v.steps++;
    return fmi2OK;
}

#ifndef OMIT_CANCEL_STEP
EXPORT fmi2Status fmi2CancelStep(fmi2Component c) { return refuse(c, "fmi2CancelStep: steps are synchronous"); }
#endif

EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *v) { (void)c; (void)k; *v = fmi2OK; return fmi2OK; }
EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v) {
    if (k != fmi2LastSuccessfulTime) return fmi2Discard;
    *v = ((Lag *)c)->v.time;
    return fmi2OK;
}
EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *v) { (void)c; (void)k; (void)v; return fmi2Discard; }
EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v) {
    (void)c;
    if (k != fmi2Terminated) return fmi2Discard;
    *v = 0;
    return fmi2OK;
}
EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *v) { (void)c; (void)k; (void)v; return fmi2Discard; }
