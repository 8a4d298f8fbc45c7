/* A second hand-written FMI 2.0 Co-Simulation FMU in C, with no code from this project: an
 * integrator  dx/dt = gain u  (x starts at 0, u is a bounded input), plus an Integer, a Boolean
 * and a String parameter that are only stored and returned. With its input left at its start
 * value 0 the output never leaves 0, which is what makes a state probe vacuous. The tests
 * (rotorfmu/tests/verify.rs) compile it with `cc`; compile-time switches build broken variants:
 *   -DZERO_START          fmi2Instantiate leaves gain at 0 although its start is 1
 *   -DWRONG_OTHER_STARTS  order, enabled and label do not start at their declared values
 *   -DCONSTANT_OUTPUT     x stays 0 whatever the input (outputs that never change)
 *   -DIGNORE_SET_STATE    fmi2SetFMUstate restores the time only, not x (a broken state)
 *   -DLATE_OUTPUT         x stays 0 until t = 5 (an FMU that acts only late, as a sampled
 *                         logic evaluating long windows does)
 *   -DRESET_KEEPS_STATE   fmi2Reset returns fmi2OK but keeps x and the time
 *   -DACCEPT_ANY_CATEGORY fmi2SetDebugLogging accepts any category
 *   -DSTRING_BY_POINTER   fmi2SetString keeps the caller's pointer instead of a copy
 *   -DNAIVE_RESOURCE_PATH fmi2Instantiate cuts "file://" off the resource location, decodes no
 *                         %XX and opens resources/drive.txt there: NULL for file:/ or a %20
 *   -DSHARED_SCRATCH      fmi2DoStep goes through one static variable for all instances (a data
 *                         race when two threads step at once)
 *   -DLEFTOVER_THREAD     every instance starts a thread that is never stopped (it runs on in
 *                         the unloaded binary after dlclose); compile with -pthread */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#if defined(SHARED_SCRATCH) || defined(LEFTOVER_THREAD)
#include <unistd.h>
#endif
#ifdef LEFTOVER_THREAD
#include <pthread.h>
#endif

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
typedef struct {
    const fmi2CallbackLogger logger;
    void *(*const allocateMemory)(size_t, size_t);
    void (*const freeMemory)(void *);
    void (*const stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    const fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

#define EXPORT __attribute__((visibility("default")))
#define GUID "{5d1f0c2a-7b1e-4c55-9a0e-3f1d2c4b6a01}"

/* Value references: Real 0 gain, 1 u, 2 x; Integer 0 order; Boolean 0 enabled; String 0 label. */
enum { VR_GAIN, VR_U, VR_X, N_REAL };
enum { INSTANTIATED, INIT_MODE, STEP_COMPLETE, TERMINATED };

typedef struct {
    double real[N_REAL];
    double time;
} Values;

typedef struct {
    int state;
    Values v;
    int order;
    int enabled;
    char *label;           /* a copy the FMU owns */
    const char *label_set; /* -DSTRING_BY_POINTER: the caller's pointer */
    const fmi2CallbackFunctions *cb;
} Drive;

static fmi2Status refuse(Drive *m, const char *msg) {
    if (m && m->cb && m->cb->logger) m->cb->logger(m->cb->componentEnvironment, "drive", fmi2Error, "logStatusError", "%s", msg);
    return fmi2Error;
}

EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char *fmi2GetVersion(void) { return "2.0"; }
/* logStatusError is the one category (declared in LogCategories); any other is an illegal argument. */
EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[]) {
    (void)on;
#ifdef ACCEPT_ANY_CATEGORY
    (void)c; (void)n; (void)cat;
#else
    for (size_t i = 0; i < n; i++)
        if (!cat || !cat[i] || strcmp(cat[i], "logStatusError") != 0) return refuse(c, "fmi2SetDebugLogging: unknown log category");
#endif
    return fmi2OK;
}

static int set_label(Drive *m, const char *s) {
    size_t n = strlen(s) + 1;
    char *copy = malloc(n);
    if (!copy) return 0;
    memcpy(copy, s, n);
    free(m->label);
    m->label = copy;
    return 1;
}

/* The values fmi2Instantiate (and fmi2Reset) start from. */
static void start_values(Drive *m) {
    memset(&m->v, 0, sizeof m->v);
#ifndef ZERO_START
    m->v.real[VR_GAIN] = 1.0;
#endif
#ifdef WRONG_OTHER_STARTS
    m->order = 4;
    m->enabled = 0;
    set_label(m, "other");
#else
    m->order = 3;
    m->enabled = 1;
    set_label(m, "drive & co");
#endif
    m->label_set = NULL;
    m->state = INSTANTIATED;
}

#ifdef LEFTOVER_THREAD
static volatile long ticks;
static void *ticker(void *arg) {
    (void)arg;
    for (;;) {
        usleep(1000);
        ticks++;
    }
    return NULL;
}
#endif

EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                                     const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    (void)name; (void)resources; (void)visible; (void)logging;
    if (type != fmi2CoSimulation || !guid || strcmp(guid, GUID) != 0) return NULL;
#ifdef NAIVE_RESOURCE_PATH
    char path[4096];
    if (!resources || strncmp(resources, "file://", 7) != 0) return NULL;
    snprintf(path, sizeof path, "%sdrive.txt", resources + 7);
    FILE *f = fopen(path, "r");
    if (!f) return NULL;
    fclose(f);
#endif
    Drive *m = calloc(1, sizeof(Drive));
    if (!m) return NULL;
    m->cb = cb;
    start_values(m);
    if (!m->label) {
        free(m);
        return NULL;
    }
#ifdef LEFTOVER_THREAD
    pthread_t worker;
    if (pthread_create(&worker, NULL, ticker, NULL) == 0) pthread_detach(worker);
#endif
    return m;
}

EXPORT void fmi2FreeInstance(fmi2Component c) {
    if (!c) return;
    free(((Drive *)c)->label);
    free(c);
}

EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDef, fmi2Real tol, fmi2Real start, fmi2Boolean stopDef, fmi2Real stop) {
    Drive *m = c;
    (void)tolDef; (void)tol; (void)stopDef; (void)stop;
    if (m->state != INSTANTIATED) return refuse(m, "fmi2SetupExperiment: illegal call");
    m->v.time = start;
    return fmi2OK;
}

EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    Drive *m = c;
    if (m->state != INSTANTIATED) return refuse(m, "fmi2EnterInitializationMode: illegal call");
    m->state = INIT_MODE;
    return fmi2OK;
}

EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Drive *m = c;
    if (m->state != INIT_MODE) return refuse(m, "fmi2ExitInitializationMode: illegal call");
    m->state = STEP_COMPLETE;
    return fmi2OK;
}

EXPORT fmi2Status fmi2Terminate(fmi2Component c) { ((Drive *)c)->state = TERMINATED; return fmi2OK; }
EXPORT fmi2Status fmi2Reset(fmi2Component c) {
    Drive *m = c;
#ifdef RESET_KEEPS_STATE
    Values kept = m->v;
    start_values(m);
    m->v = kept;
#else
    start_values(m);
#endif
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
    Drive *m = c;
    if (m->state == INSTANTIATED) return refuse(m, "fmi2GetReal: illegal call");
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= N_REAL) return refuse(m, "fmi2GetReal: unknown value reference");
        value[i] = m->v.real[vr[i]];
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer value[]) {
    Drive *m = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != 0) return refuse(m, "fmi2GetInteger: unknown value reference");
        value[i] = m->order;
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean value[]) {
    Drive *m = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != 0) return refuse(m, "fmi2GetBoolean: unknown value reference");
        value[i] = m->enabled;
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String value[]) {
    Drive *m = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != 0) return refuse(m, "fmi2GetString: unknown value reference");
        value[i] = m->label_set ? m->label_set : m->label;
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {
    Drive *m = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] > VR_U) return refuse(m, "fmi2SetReal: unknown or read-only value reference");
        if (vr[i] == VR_GAIN && m->state != INSTANTIATED && m->state != INIT_MODE) return refuse(m, "fmi2SetReal: gain is fixed");
        m->v.real[vr[i]] = value[i];
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer value[]) {
    (void)vr; (void)value;
    return n == 0 ? fmi2OK : refuse(c, "fmi2SetInteger: not settable here");
}

EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean value[]) {
    (void)vr; (void)value;
    return n == 0 ? fmi2OK : refuse(c, "fmi2SetBoolean: not settable here");
}

EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String value[]) {
    Drive *m = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != 0) return refuse(m, "fmi2SetString: unknown value reference");
        if (m->state != INSTANTIATED && m->state != INIT_MODE) return refuse(m, "fmi2SetString: label is fixed");
        if (!value[i]) return refuse(m, "fmi2SetString: NULL string");
#ifdef STRING_BY_POINTER
        m->label_set = value[i];
#else
        if (!set_label(m, value[i])) return refuse(m, "fmi2SetString: out of memory");
#endif
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) {
    Values *copy = *s ? *s : malloc(sizeof(Values));
    if (!copy) return fmi2Error;
    *copy = ((Drive *)c)->v;
    *s = copy;
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) {
    if (!s) return refuse(c, "fmi2SetFMUstate: NULL state");
#ifdef IGNORE_SET_STATE
    ((Drive *)c)->v.time = ((Values *)s)->time;
#else
    ((Drive *)c)->v = *(Values *)s;
#endif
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
    Drive *m = c;
    (void)noSetPrior;
    if (m->state != STEP_COMPLETE) return refuse(m, "fmi2DoStep: illegal call");
    if (!(h > 0)) return refuse(m, "fmi2DoStep: the step size must be > 0");
    if (t - m->v.time > 1e-9 * (1 + (t < 0 ? -t : t)) || m->v.time - t > 1e-9 * (1 + (t < 0 ? -t : t))) return refuse(m, "fmi2DoStep: wrong communication point");
#if defined(LATE_OUTPUT)
    if (t + h > 5.0) m->v.real[VR_X] += m->v.real[VR_GAIN] * m->v.real[VR_U] * h;
#elif defined(SHARED_SCRATCH)
    static double scratch;
    scratch = m->v.real[VR_X];
    usleep(100);
    scratch += m->v.real[VR_GAIN] * m->v.real[VR_U] * h;
    m->v.real[VR_X] = scratch;
#elif !defined(CONSTANT_OUTPUT)
    m->v.real[VR_X] += m->v.real[VR_GAIN] * m->v.real[VR_U] * h;
#endif
    m->v.time = t + h;
    return fmi2OK;
}

EXPORT fmi2Status fmi2CancelStep(fmi2Component c) { return refuse(c, "fmi2CancelStep: steps are synchronous"); }
EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *v) { (void)c; (void)k; *v = fmi2OK; return fmi2OK; }
EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v) {
    if (k != fmi2LastSuccessfulTime) return fmi2Discard;
    *v = ((Drive *)c)->v.time;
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
