/* A hostile FMI 2.0 co-simulation master for memcheck runs (scripts/memcheck.sh).
 *
 * Loads the FMU's shared library with dlopen/dlsym (only the 34 standard fmi2*
 * functions: no other symbol, no header of the FMU), then
 *   1. drives several live instances with a few thousand pseudo-random calls (seeded
 *      PRNG): legal and illegal sequences, valid and unknown value references, nvr = 0,
 *      NULL arrays, huge arrays, NaN/inf/huge values, DoStep with odd step sizes, FMU
 *      states got/set/freed/serialized/deserialized (also corrupted, truncated, random
 *      and foreign blobs, states of another instance), Reset, and instances freed with
 *      states still allocated (fmi2FreeInstance must free them);
 *   2. unloads the library and runs N load/use/unload cycles (dlopen ... dlclose).
 * Every fmi2Status returned must be 0..4 (fmi2OK..fmi2Fatal), every logger call must
 * carry a valid status and non-NULL strings, a valid fmi2Instantiate must succeed and
 * an invalid one must return NULL; the run must see both OK and Error results. Any
 * violation prints a message and exits 1; valgrind adds memory errors and leaks.
 *
 * The variables come from vars.h, generated from modelDescription.xml by the script.
 *
 *   host LIB RESOURCE_URI [RESOURCE_URI...] [-seed S] [-calls N] [-cycles N]
 *        [-instances K] [-tmax T]
 */
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vars.h" /* MD_GUID, R_*, I_*, B_* value-reference arrays (generated) */

/* ---- FMI 2.0 types (fmi2TypesPlatform.h, fmi2FunctionTypes.h) ---- */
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
typedef int fmi2Status; /* enum: OK, Warning, Discard, Error, Fatal, Pending */
typedef int fmi2Type;   /* enum: ModelExchange, CoSimulation */
typedef int fmi2StatusKind;
enum { OK = 0, WARNING, DISCARD, ERROR, FATAL, PENDING };

typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String,
                                   fmi2String, ...);
typedef void *(*fmi2CallbackAllocateMemory)(size_t, size_t);
typedef void (*fmi2CallbackFreeMemory)(void *);
typedef void (*fmi2StepFinished)(fmi2ComponentEnvironment, fmi2Status);
typedef struct {
    fmi2CallbackLogger logger;
    fmi2CallbackAllocateMemory allocateMemory;
    fmi2CallbackFreeMemory freeMemory;
    fmi2StepFinished stepFinished;
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

typedef struct {
    const char *(*GetTypesPlatform)(void);
    const char *(*GetVersion)(void);
    fmi2Status (*SetDebugLogging)(fmi2Component, fmi2Boolean, size_t, const fmi2String[]);
    fmi2Component (*Instantiate)(fmi2String, fmi2Type, fmi2String, fmi2String,
                                 const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
    void (*FreeInstance)(fmi2Component);
    fmi2Status (*SetupExperiment)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean,
                                  fmi2Real);
    fmi2Status (*EnterInitializationMode)(fmi2Component);
    fmi2Status (*ExitInitializationMode)(fmi2Component);
    fmi2Status (*Terminate)(fmi2Component);
    fmi2Status (*Reset)(fmi2Component);
    fmi2Status (*GetReal)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Real[]);
    fmi2Status (*GetInteger)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Integer[]);
    fmi2Status (*GetBoolean)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Boolean[]);
    fmi2Status (*GetString)(fmi2Component, const fmi2ValueReference[], size_t, fmi2String[]);
    fmi2Status (*SetReal)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Real[]);
    fmi2Status (*SetInteger)(fmi2Component, const fmi2ValueReference[], size_t,
                             const fmi2Integer[]);
    fmi2Status (*SetBoolean)(fmi2Component, const fmi2ValueReference[], size_t,
                             const fmi2Boolean[]);
    fmi2Status (*SetString)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2String[]);
    fmi2Status (*GetFMUstate)(fmi2Component, fmi2FMUstate *);
    fmi2Status (*SetFMUstate)(fmi2Component, fmi2FMUstate);
    fmi2Status (*FreeFMUstate)(fmi2Component, fmi2FMUstate *);
    fmi2Status (*SerializedFMUstateSize)(fmi2Component, fmi2FMUstate, size_t *);
    fmi2Status (*SerializeFMUstate)(fmi2Component, fmi2FMUstate, fmi2Byte[], size_t);
    fmi2Status (*DeSerializeFMUstate)(fmi2Component, const fmi2Byte[], size_t, fmi2FMUstate *);
    fmi2Status (*GetDirectionalDerivative)(fmi2Component, const fmi2ValueReference[], size_t,
                                           const fmi2ValueReference[], size_t, const fmi2Real[],
                                           fmi2Real[]);
    fmi2Status (*SetRealInputDerivatives)(fmi2Component, const fmi2ValueReference[], size_t,
                                          const fmi2Integer[], const fmi2Real[]);
    fmi2Status (*GetRealOutputDerivatives)(fmi2Component, const fmi2ValueReference[], size_t,
                                           const fmi2Integer[], fmi2Real[]);
    fmi2Status (*DoStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
    fmi2Status (*CancelStep)(fmi2Component);
    fmi2Status (*GetStatus)(fmi2Component, fmi2StatusKind, fmi2Status *);
    fmi2Status (*GetRealStatus)(fmi2Component, fmi2StatusKind, fmi2Real *);
    fmi2Status (*GetIntegerStatus)(fmi2Component, fmi2StatusKind, fmi2Integer *);
    fmi2Status (*GetBooleanStatus)(fmi2Component, fmi2StatusKind, fmi2Boolean *);
    fmi2Status (*GetStringStatus)(fmi2Component, fmi2StatusKind, fmi2String *);
} Api;

static const char *const NAMES[] = {
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging", "fmi2Instantiate",
    "fmi2FreeInstance", "fmi2SetupExperiment", "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset", "fmi2GetReal",
    "fmi2GetInteger", "fmi2GetBoolean", "fmi2GetString", "fmi2SetReal", "fmi2SetInteger",
    "fmi2SetBoolean", "fmi2SetString", "fmi2GetFMUstate", "fmi2SetFMUstate",
    "fmi2FreeFMUstate", "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate", "fmi2GetDirectionalDerivative", "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives", "fmi2DoStep", "fmi2CancelStep", "fmi2GetStatus",
    "fmi2GetRealStatus", "fmi2GetIntegerStatus", "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
};
#define N_FUNCS (sizeof NAMES / sizeof NAMES[0])
_Static_assert(N_FUNCS == 34, "FMI 2.0 co-simulation has 34 functions");
_Static_assert(sizeof(Api) == N_FUNCS * sizeof(void *), "Api has one pointer per function");

/* ---- checks ---- */
static unsigned long long n_calls, n_status[6], n_log;
/* Values the FMU returned are used (counted and printed), so that valgrind reports any
 * it left uninitialised. */
static unsigned long long n_values, n_nonfinite;
static void use_real(double v) { n_values++; if (!(v - v == 0.0)) n_nonfinite++; }
static void use_int(int v) { n_values++; if (v == -12345678) n_nonfinite++; }
static const char *current_op = "start";

static void die(const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "host: FAIL (during %s, call %llu): ", current_op, n_calls);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    exit(1);
}

static fmi2Status check(fmi2Status s, const char *what) {
    n_calls++;
    if (s < OK || s > FATAL) die("%s returned %d, not an fmi2Status 0..4", what, s);
    n_status[s]++;
    return s;
}
#define CHECK(call) check((call), #call)

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    (void)env;
    n_log++;
    if (status < OK || status > PENDING) die("logger got status %d", status);
    if (!name || !category || !message) die("logger got a NULL string");
    char buf[4096];
    va_list ap;
    va_start(ap, message);
    vsnprintf(buf, sizeof buf, message, ap);
    va_end(ap);
    if (getenv("HOST_VERBOSE")) fprintf(stderr, "  [%s %d %s] %s\n", name, status, category, buf);
}

/* ---- PRNG: splitmix64 ---- */
static uint64_t rng_state;
static uint64_t next(void) {
    uint64_t z = (rng_state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}
static unsigned below(unsigned n) { return (unsigned)(next() % n); }
static double uniform(double a, double b) { return a + (b - a) * ((next() >> 11) * 0x1.0p-53); }
static int chance(double p) { return uniform(0, 1) < p; }
#define PICK(arr) (arr[below(sizeof arr / sizeof arr[0])])

static const double WEIRD[] = {NAN, INFINITY, -INFINITY, 1e308, -1e308, 0.0, -0.0, -1.0,
                               5e-324, 1e-300, 145600.0, -145600.0, 1e6, 2.5};
static const fmi2ValueReference BAD_VR[] = {N_VARS, N_VARS + 7, 99999, 0x7fffffffu,
                                            0xffffffffu};
static const double STEPS[] = {1e-3, 1e-3, 1e-3, 5e-3, 1e-2, 2.5e-4, 3.7e-3, 1e-9, 1e-300,
                               0.0, -1e-3, NAN, INFINITY, 1e-2};

static double value_for(void) {
    return chance(0.3) ? PICK(WEIRD) : uniform(-1e4, 1e4);
}

static fmi2ValueReference vr_from(const fmi2ValueReference *ok, size_t n) {
    if (chance(0.1) || n == 0) return PICK(BAD_VR);
    if (chance(0.15)) {
        /* a reference of another type, or any of the model's */
        return below(N_VARS);
    }
    return ok[below((unsigned)n)];
}

/* ---- instances ---- */
#define MAX_INST 4
#define MAX_STATES 6
#define MAX_BLOBS 4
typedef struct {
    fmi2Component c;
    double t;          /* the FMU time, as far as this master knows */
    fmi2FMUstate st[MAX_STATES];
    char *blob[MAX_BLOBS];
    size_t blob_len[MAX_BLOBS];
} Slot;

static Api api;
static void *lib;
static fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
static const char *resources[8];
static int n_resources;
static int n_inst = 3;
static double tmax = 1.0;
static Slot slots[MAX_INST];
static size_t big_n = 100000;

static void load(const char *path) {
    lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) die("dlopen %s: %s", path, dlerror());
    void **fp = (void **)&api;
    for (size_t i = 0; i < N_FUNCS; i++) {
        fp[i] = dlsym(lib, NAMES[i]);
        if (!fp[i]) die("the library does not export %s", NAMES[i]);
    }
    if (strcmp(api.GetVersion(), "2.0") != 0) die("fmi2GetVersion is `%s`", api.GetVersion());
    if (strcmp(api.GetTypesPlatform(), "default") != 0) die("fmi2GetTypesPlatform is not default");
}

static void unload(void) {
    if (dlclose(lib) != 0) die("dlclose: %s", dlerror());
    lib = NULL;
    memset(&api, 0, sizeof api);
}

static fmi2Component instantiate_valid(const char *name, int logging) {
    const char *res = resources[below((unsigned)n_resources)];
    fmi2Component c = api.Instantiate(name, 1, MD_GUID, res, &callbacks, 0, logging);
    n_calls++;
    if (!c) die("a valid fmi2Instantiate (resources %s) returned NULL", res);
    return c;
}

static void op_instantiate_invalid(void) {
    static const char *bad_res[] = {"file:///nonexistent/dir/for/memcheck", "http://localhost/x",
                                    "file://", "relative/path", "file:///%zz%00", ""};
    fmi2CallbackFunctions no_logger = {NULL, calloc, free, NULL, NULL};
    const char *res = resources[0];
    fmi2Component c = NULL;
    switch (below(8)) {
    case 0: c = api.Instantiate("bad", 1, "{00000000-0000-0000-0000-000000000000}", res,
                                &callbacks, 0, 0); break;
    case 1: c = api.Instantiate("bad", 1, NULL, res, &callbacks, 0, 1); break;
    case 2: c = api.Instantiate("bad", 1, MD_GUID, res, NULL, 0, 0); break;
    case 3: c = api.Instantiate("bad", 1, MD_GUID, res, &no_logger, 0, 0); break;
    case 4: c = api.Instantiate("", 1, MD_GUID, res, &callbacks, 0, 0); break;
    case 5: c = api.Instantiate(NULL, 1, MD_GUID, res, &callbacks, 0, 0); break;
    case 6: c = api.Instantiate("me", 0, MD_GUID, res, &callbacks, 0, 0); break;
    default: c = api.Instantiate("bad", 1, MD_GUID, PICK(bad_res), &callbacks, 0, 1); break;
    }
    n_calls++;
    if (c) die("an invalid fmi2Instantiate returned an instance");
}

static void free_slot(Slot *s) {
    if (!s->c) return;
    /* Free some states ourselves; leave the others to fmi2FreeInstance. */
    for (int i = 0; i < MAX_STATES; i++)
        if (s->st[i] && chance(0.5)) CHECK(api.FreeFMUstate(s->c, &s->st[i]));
    api.FreeInstance(s->c);
    n_calls++;
    for (int i = 0; i < MAX_BLOBS; i++) free(s->blob[i]);
    memset(s, 0, sizeof *s);
}

static void op_set_real(Slot *s) {
    size_t n = chance(0.1) ? 0 : 1 + below(6);
    fmi2ValueReference vr[8];
    double v[8];
    const int input_only = chance(0.5);
    for (size_t i = 0; i < n; i++) {
        vr[i] = input_only ? vr_from(R_INPUT, N_R_INPUT) : vr_from(R_ALL, N_R_ALL);
        v[i] = value_for();
    }
    switch (below(12)) {
    case 0: CHECK(api.SetReal(s->c, NULL, n ? n : 1, v)); break;
    case 1: CHECK(api.SetReal(s->c, vr, n ? n : 1, NULL)); break;
    default: CHECK(api.SetReal(s->c, vr, n, v)); break;
    }
}

static void op_get_real(Slot *s) {
    size_t n = chance(0.1) ? 0 : 1 + below(8);
    fmi2ValueReference vr[8];
    double v[8];
    for (size_t i = 0; i < n; i++) vr[i] = vr_from(R_ALL, N_R_ALL);
    switch (below(12)) {
    case 0: CHECK(api.GetReal(s->c, NULL, n ? n : 1, v)); break;
    case 1: CHECK(api.GetReal(s->c, vr, n ? n : 1, NULL)); break;
    default:
        if (CHECK(api.GetReal(s->c, vr, n, v)) == OK)
            for (size_t i = 0; i < n; i++) use_real(v[i]);
        break;
    }
}

/* A huge call: every Real (or every output) repeated to big_n entries. */
static void op_big(Slot *s) {
    fmi2ValueReference *vr = malloc(big_n * sizeof *vr);
    double *v = malloc(big_n * sizeof *v);
    if (!vr || !v) die("out of memory");
    const int outputs = chance(0.5);
    for (size_t i = 0; i < big_n; i++) {
        vr[i] = outputs ? R_OUTPUT[i % N_R_OUTPUT] : R_INPUT[i % N_R_INPUT];
        v[i] = (double)(i % 1000);
    }
    if (outputs) {
        if (CHECK(api.GetReal(s->c, vr, big_n, v)) == OK)
            for (size_t i = 0; i < big_n; i += 997) use_real(v[i]);
    } else {
        CHECK(api.SetReal(s->c, vr, big_n, v));
    }
    free(vr);
    free(v);
}

static void op_int_bool(Slot *s) {
    static const int IVALS[] = {0, 1, 1, 0, -1, 7, 2, -2147483647 - 1, 2147483647};
    fmi2ValueReference vr[4];
    size_t n = chance(0.1) ? 0 : 1 + below(3);
    int iv[4];
    switch (below(6)) {
    case 0:
        for (size_t i = 0; i < n; i++) vr[i] = vr_from(I_ALL, N_I_ALL), iv[i] = PICK(IVALS);
        CHECK(api.SetInteger(s->c, vr, n, iv));
        break;
    case 1:
        for (size_t i = 0; i < n; i++) vr[i] = vr_from(I_ALL, N_I_ALL);
        if (CHECK(api.GetInteger(s->c, chance(0.1) ? NULL : vr, n, iv)) == OK)
            for (size_t i = 0; i < n; i++) use_int(iv[i]);
        break;
    case 2:
        for (size_t i = 0; i < n; i++) vr[i] = vr_from(B_ALL, N_B_ALL), iv[i] = PICK(IVALS);
        CHECK(api.SetBoolean(s->c, vr, n, iv));
        break;
    case 3:
        for (size_t i = 0; i < n; i++) vr[i] = vr_from(B_ALL, N_B_ALL);
        int *out = chance(0.1) ? NULL : iv;
        if (CHECK(api.GetBoolean(s->c, vr, n, out)) == OK && out)
            for (size_t i = 0; i < n; i++) use_int(iv[i]);
        break;
    case 4: {
        fmi2String sv[4] = {"a", "b", "c", "d"};
        for (size_t i = 0; i < n; i++) vr[i] = below(N_VARS + 2);
        CHECK(api.SetString(s->c, chance(0.1) ? NULL : vr, n, sv));
        break;
    }
    default: {
        fmi2String sv[4] = {0};
        for (size_t i = 0; i < n; i++) vr[i] = below(N_VARS + 2);
        CHECK(api.GetString(s->c, vr, n, sv));
        break;
    }
    }
}

static unsigned long long n_steps_ok;
static double sim_time;

/* Reset and initialize: back to a running instance at t = 0. */
static void restart(Slot *s) {
    CHECK(api.Reset(s->c));
    CHECK(api.SetupExperiment(s->c, 0, 0.0, 0.0, 0, 0.0));
    CHECK(api.EnterInitializationMode(s->c));
    CHECK(api.ExitInitializationMode(s->c));
    s->t = 0.0;
}

static void op_step(Slot *s) {
    double t;
    /* Keep the simulated time, and so the wall time, bounded; and mostly step a running
     * instance (one not initialized, terminated or failed gets restarted). */
    if (s->t > tmax || (CHECK(api.GetRealStatus(s->c, 2, &t)) != OK && chance(0.7))) {
        restart(s);
        return;
    }
    double h = PICK(STEPS);
    double ccp = chance(0.92) ? s->t : s->t + PICK(WEIRD);
    if (CHECK(api.DoStep(s->c, ccp, h, chance(0.5))) == OK) n_steps_ok++, sim_time += h;
    else if (chance(0.3)) restart(s); /* e.g. terminated: start over */
    if (CHECK(api.GetRealStatus(s->c, 2 /* fmi2LastSuccessfulTime */, &t)) == OK) s->t = t;
}

static void op_setup(Slot *s) {
    static const double START[] = {0.0, 0.0, 0.0, 1.0, -3.0, NAN, 1e300};
    static const double STOP[] = {10.0, 0.002, 0.0, -1.0, NAN, INFINITY};
    static const double TOL[] = {1e-6, 0.0, -1.0, NAN, 1e-12};
    CHECK(api.SetupExperiment(s->c, chance(0.5), PICK(TOL), PICK(START), chance(0.3), PICK(STOP)));
}

static void op_init(Slot *s) {
    switch (below(5)) {
    case 0: CHECK(api.EnterInitializationMode(s->c)); break;
    case 1: CHECK(api.ExitInitializationMode(s->c)); break;
    case 2: /* the whole legal sequence */
        CHECK(api.SetupExperiment(s->c, 0, 0.0, 0.0, 0, 0.0));
        CHECK(api.EnterInitializationMode(s->c));
        CHECK(api.ExitInitializationMode(s->c));
        break;
    case 3: CHECK(api.Terminate(s->c)); break;
    default:
        CHECK(api.Reset(s->c));
        break;
    }
    double t;
    if (CHECK(api.GetRealStatus(s->c, 2, &t)) == OK) s->t = t;
}

static void op_logging(Slot *s) {
    static const fmi2String CATS[] = {"logAll", "logError", "logEvents", "logStatusError",
                                      "logBogus%s%n", ""};
    fmi2String cats[3];
    size_t n = below(4);
    for (size_t i = 0; i < n; i++) cats[i] = PICK(CATS);
    if (chance(0.1)) CHECK(api.SetDebugLogging(s->c, 1, 2, NULL));
    else CHECK(api.SetDebugLogging(s->c, chance(0.3), n, cats));
}

static void op_status(Slot *s) {
    fmi2Status st;
    fmi2Real r;
    fmi2Integer i;
    fmi2Boolean b;
    fmi2String str;
    int kind = (int)below(5) - (chance(0.1) ? 100 : 0);
    switch (below(5)) {
    case 0: CHECK(api.GetStatus(s->c, kind, chance(0.1) ? NULL : &st)); break;
    case 1:
        if (CHECK(api.GetRealStatus(s->c, kind, chance(0.1) ? NULL : &r)) == OK) use_real(r);
        break;
    case 2: CHECK(api.GetIntegerStatus(s->c, kind, chance(0.1) ? NULL : &i)); break;
    case 3:
        if (CHECK(api.GetBooleanStatus(s->c, kind, chance(0.1) ? NULL : &b)) == OK) use_int(b);
        break;
    default: CHECK(api.GetStringStatus(s->c, kind, chance(0.1) ? NULL : &str)); break;
    }
}

static void op_unsupported(Slot *s) {
    fmi2ValueReference u = R_OUTPUT[0], k = R_INPUT[0];
    double dv = 1.0, out = 0.0;
    int order = 1;
    switch (below(4)) {
    case 0: CHECK(api.GetDirectionalDerivative(s->c, &u, 1, &k, 1, &dv, &out)); break;
    case 1: CHECK(api.SetRealInputDerivatives(s->c, &k, 1, &order, &dv)); break;
    case 2: CHECK(api.GetRealOutputDerivatives(s->c, &u, 1, &order, &out)); break;
    default: CHECK(api.CancelStep(s->c)); break;
    }
}

static void store_blob(Slot *s, char *b, size_t n) {
    int i = (int)below(MAX_BLOBS);
    free(s->blob[i]);
    s->blob[i] = b;
    s->blob_len[i] = n;
}

static void op_state(Slot *s, Slot *other) {
    int i = (int)below(MAX_STATES);
    switch (below(9)) {
    case 0: /* new state, or overwrite one of ours */
    case 1:
        CHECK(api.GetFMUstate(s->c, &s->st[i]));
        break;
    case 2:
        if (s->st[i]) {
            if (CHECK(api.SetFMUstate(s->c, s->st[i])) == OK) {
                double t;
                if (CHECK(api.GetRealStatus(s->c, 2, &t)) == OK) s->t = t;
            }
        } else {
            CHECK(api.SetFMUstate(s->c, NULL));
        }
        break;
    case 3: { /* free; then the stale pointer once more (must be refused, not used) */
        fmi2FMUstate stale = s->st[i];
        CHECK(api.FreeFMUstate(s->c, &s->st[i]));
        if (stale && !s->st[i] && chance(0.3)) {
            CHECK(api.SetFMUstate(s->c, stale));
            CHECK(api.FreeFMUstate(s->c, &stale));
        }
        if (chance(0.1)) CHECK(api.FreeFMUstate(s->c, NULL));
        break;
    }
    case 4: /* a state of another instance: must be refused */
        if (other && other->c && other->st[i]) {
            CHECK(api.SetFMUstate(s->c, other->st[i]));
            size_t n;
            CHECK(api.SerializedFMUstateSize(s->c, other->st[i], &n));
        }
        break;
    case 5: { /* serialize: exact, too small, NULL buffer */
        size_t n = 0;
        if (CHECK(api.SerializedFMUstateSize(s->c, s->st[i], chance(0.05) ? NULL : &n)) != OK)
            break;
        size_t cap = chance(0.15) ? (n ? n - 1 : 0) : n;
        char *b = malloc(cap ? cap : 1);
        if (!b) die("out of memory");
        if (CHECK(api.SerializeFMUstate(s->c, s->st[i], chance(0.05) ? NULL : b, cap)) == OK)
            store_blob(s, b, cap);
        else
            free(b);
        break;
    }
    default: { /* deserialize: as is, corrupted, truncated, random, foreign, empty, NULL */
        const char *src = NULL;
        size_t n = 0;
        Slot *from = (other && other->c && chance(0.3)) ? other : s;
        int j = (int)below(MAX_BLOBS);
        if (from->blob[j]) src = from->blob[j], n = from->blob_len[j];
        char *b = malloc(n + 64);
        if (!b) die("out of memory");
        if (src) memcpy(b, src, n);
        switch (below(6)) {
        case 0: break;
        case 1: if (n) b[below((unsigned)n)] ^= (char)(1 + below(255)); break;
        case 2: n = n ? below((unsigned)n) : 0; break;
        case 3: n = below(64); for (size_t k = 0; k < n; k++) b[k] = (char)next(); break;
        case 4: if (n >= 8) memset(b + n - 8, 0xff, 8); break;
        default: n = 0; break;
        }
        fmi2FMUstate *dst = &s->st[i];
        if (*dst) CHECK(api.FreeFMUstate(s->c, dst));
        if (chance(0.05)) CHECK(api.DeSerializeFMUstate(s->c, NULL, 16, dst));
        else if (chance(0.05)) CHECK(api.DeSerializeFMUstate(s->c, b, n, NULL));
        else CHECK(api.DeSerializeFMUstate(s->c, b, n, dst));
        free(b);
        break;
    }
    }
}

/* Calls on a NULL instance: the FMU checks and refuses them. */
static void op_null_component(void) {
    double v;
    fmi2ValueReference vr = 0;
    fmi2FMUstate st = NULL;
    switch (below(6)) {
    case 0: CHECK(api.DoStep(NULL, 0.0, 1e-3, 0)); break;
    case 1: CHECK(api.GetReal(NULL, &vr, 1, &v)); break;
    case 2: CHECK(api.Reset(NULL)); break;
    case 3: CHECK(api.GetFMUstate(NULL, &st)); break;
    case 4: CHECK(api.EnterInitializationMode(NULL)); break;
    default: api.FreeInstance(NULL); n_calls++; break;
    }
}

static void random_calls(unsigned long calls) {
    char name[32];
    for (unsigned long k = 0; k < calls; k++) {
        Slot *s = &slots[below((unsigned)n_inst)];
        Slot *other = &slots[below((unsigned)n_inst)];
        if (other == s) other = NULL;
        if (!s->c) {
            current_op = "instantiate";
            if (chance(0.2)) op_instantiate_invalid();
            snprintf(name, sizeof name, "inst%lu", k);
            s->c = instantiate_valid(name, chance(0.3));
            s->t = 0.0;
            if (chance(0.7)) { /* usually straight to a running instance */
                CHECK(api.SetupExperiment(s->c, 0, 0.0, 0.0, 0, 0.0));
                CHECK(api.EnterInitializationMode(s->c));
                CHECK(api.ExitInitializationMode(s->c));
            }
            continue;
        }
        unsigned r = below(100);
        if (r < 30) current_op = "step", op_step(s);
        else if (r < 42) current_op = "setReal", op_set_real(s);
        else if (r < 52) current_op = "getReal", op_get_real(s);
        else if (r < 58) current_op = "int/bool/string", op_int_bool(s);
        else if (r < 74) current_op = "FMU state", op_state(s, other);
        else if (r < 80) current_op = "init/terminate/reset", op_init(s);
        else if (r < 83) current_op = "setup", op_setup(s);
        else if (r < 86) current_op = "logging", op_logging(s);
        else if (r < 90) current_op = "status", op_status(s);
        else if (r < 92) current_op = "unsupported", op_unsupported(s);
        else if (r < 93) current_op = "huge array", op_big(s);
        else if (r < 94) current_op = "NULL component", op_null_component();
        else if (r < 97) current_op = "invalid instantiate", op_instantiate_invalid();
        else current_op = "free instance", free_slot(s);
    }
    current_op = "free all";
    for (int i = 0; i < n_inst; i++) free_slot(&slots[i]);
}

/* One load/use/unload cycle. */
static void cycle(const char *path) {
    load(path);
    fmi2Component c = instantiate_valid("cycle", 0);
    CHECK(api.SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0));
    CHECK(api.EnterInitializationMode(c));
    CHECK(api.ExitInitializationMode(c));
    double t = 0.0;
    for (int i = 0; i < 5; i++, t += 1e-3) CHECK(api.DoStep(c, t, 1e-3, 1));
    fmi2FMUstate st = NULL;
    size_t n = 0;
    CHECK(api.GetFMUstate(c, &st));
    CHECK(api.SerializedFMUstateSize(c, st, &n));
    char *b = malloc(n ? n : 1);
    CHECK(api.SerializeFMUstate(c, st, b, n));
    fmi2FMUstate st2 = NULL;
    CHECK(api.DeSerializeFMUstate(c, b, n, &st2));
    free(b);
    CHECK(api.FreeFMUstate(c, &st));
    api.FreeInstance(c); /* st2 is left for fmi2FreeInstance */
    n_calls++;
    unload();
}

int main(int argc, char **argv) {
    const char *path = NULL;
    unsigned long long seed = 20261214, calls = 3000, cycles = 10;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "-seed") && v) seed = strtoull(v, NULL, 0), i++;
        else if (!strcmp(a, "-calls") && v) calls = strtoull(v, NULL, 0), i++;
        else if (!strcmp(a, "-cycles") && v) cycles = strtoull(v, NULL, 0), i++;
        else if (!strcmp(a, "-instances") && v) n_inst = atoi(v), i++;
        else if (!strcmp(a, "-tmax") && v) tmax = atof(v), i++;
        else if (!strcmp(a, "-big") && v) big_n = strtoull(v, NULL, 0), i++;
        else if (a[0] == '-') die("unknown option %s", a);
        else if (!path) path = a;
        else if (n_resources < 8) resources[n_resources++] = a;
    }
    if (!path || n_resources == 0 || n_inst < 1 || n_inst > MAX_INST)
        die("usage: host LIB RESOURCE_URI... [-seed S] [-calls N] [-cycles N] [-instances 1..4] "
            "[-tmax T] [-big N]");
    rng_state = seed;
    printf("host: %s, %d resource dir(s), seed %llu, %llu random calls on %d instances, "
           "%llu load/unload cycles\n", path, n_resources, seed, calls, n_inst, cycles);

    load(path);
    random_calls(calls);
    unload();
    unsigned long long random_total = n_calls;
    for (unsigned long long i = 0; i < cycles; i++) current_op = "load/unload cycle", cycle(path);

    printf("host: %llu calls (%llu random), statuses: ok %llu, warning %llu, discard %llu, "
           "error %llu, fatal %llu; %llu log messages; %llu DoSteps OK (%.3f s simulated); "
           "%llu values read (%llu not finite)\n",
           n_calls, random_total, n_status[OK], n_status[WARNING], n_status[DISCARD],
           n_status[ERROR], n_status[FATAL], n_log, n_steps_ok, sim_time, n_values, n_nonfinite);
    if (calls >= 500 && (n_status[OK] < calls / 10 || n_status[ERROR] < calls / 20 ||
                         n_steps_ok < calls / 20))
        die("too few OK, Error or DoStep results: the random calls did not exercise the FMU");
    if (n_status[FATAL]) die("%llu calls returned fmi2Fatal", n_status[FATAL]);
    printf("host: ok\n");
    return 0;
}
