/* The plant FMU's whole FMI 2 step path through its C ABI (issue #19): the FMI layer
 * (argument and state checks, variable lookup, the FMU's input and step code) and the
 * plant's advance, for instruction counts under callgrind.
 *
 * Runs the paper's reference scenario (830 steps of 1 ms, f_sep = 145.6 kN from 0.3 s
 * to 0.36 s) REPEATS times, each on a fresh instance, in one of two modes:
 *
 *   plain   fmi2DoStep alone (fmi2SetReal of f_sep at the pulse's two edges only);
 *   closed  fmi2SetReal(M_elev) + fmi2DoStep at every step, M_elev its start value
 *           +/- 5 N m, alternating (f_sep set in the same call at the edges).
 *
 * plain3 and closed3 are the same through the FMI 3.0 ABI of the same library
 * (fmi3SetFloat64 + fmi3DoStep; instantiated without event mode, or with eventModeUsed
 * and earlyReturnAllowed when a sixth argument `events` is given); MODEL_DESCRIPTION is
 * then the FMI 3.0 one (modelDescription/fmi3/).
 *
 * It prints the final pitch and the best time of one repeat's step loop per step
 * (CLOCK_MONOTONIC; for a side-by-side wall-clock comparison, not under valgrind).
 *
 * Only the step loops are counted: callgrind's collection is switched on around them
 * (CALLGRIND_TOGGLE_COLLECT; run with --collect-atstart=no), so instantiation and
 * initialisation stay out, and instructions / (REPEATS * 830) is the cost of one step.
 *
 *   cc -O2 -o target/layer_cost benches/layer_cost.c -ldl
 *   valgrind --tool=callgrind --collect-atstart=no target/layer_cost \
 *       target/release/libuuv_tmv_fmu.so modelDescription/UuvTmvSeparation.xml closed 1 \
 *       "$PWD/resources"
 *   valgrind --tool=callgrind --collect-atstart=no target/layer_cost \
 *       target/release/libuuv_tmv_fmu.so modelDescription/fmi3/UuvTmvSeparation.xml closed3 1 \
 *       "$PWD/resources"
 */
#include <dlfcn.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#else /* built without valgrind's headers: timing only */
#define CALLGRIND_TOGGLE_COLLECT
#endif

/* The best (least) time of one repeat's step loop, ns; printed per step. */
static double best_ns = 1e300;

/* The reference scenario: 830 steps of 1 ms, f_sep = 145.6 kN from step 300 to 360. */
#define STEPS 830
#define PULSE_ON 300
#define PULSE_OFF 360
#define PULSE_FORCE 145600.0

/* The pulse at step k: f_sep into *f_sep; whether the pulse has an edge there. */
static int pulse(int k, double *f_sep) {
    *f_sep = (k >= PULSE_ON && k < PULSE_OFF) ? PULSE_FORCE : 0.0;
    return k == PULSE_ON || k == PULSE_OFF;
}

/* The closed loop's M_elev at step k: its start value `base` +/- 5 N m, alternating. */
static double moment(int k, double base) { return base + (k % 2 == 0 ? 5.0 : -5.0); }

static double now_ns(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e9 + ts.tv_nsec;
}

typedef void *Component;
typedef int Status;
typedef struct {
    void (*logger)(void *, const char *, Status, const char *, const char *, ...);
    void *(*allocate)(size_t, size_t);
    void (*free)(void *);
    void (*step_finished)(void *, Status);
    void *env;
} Callbacks;

static void logger(void *env, const char *name, Status s, const char *cat, const char *fmt, ...) {
    (void)env; (void)name; (void)s; (void)cat; (void)fmt;
}

static char *slurp(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) { perror(path); exit(2); }
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *b = malloc(n + 1);
    if (fread(b, 1, n, f) != (size_t)n) { perror(path); exit(2); }
    b[n] = 0;
    fclose(f);
    return b;
}

/* The element of FMI 2.0 variables (FMI 3.0's are typed: <Float64 ...). */
static const char *var_element = "ScalarVariable";

/* The attribute `key` of the variable named `name` (or of the root when name is NULL),
 * copied into out. */
static void attr(const char *md, const char *name, const char *key, char *out, size_t cap) {
    const char *p = md;
    if (name) {
        char pat[128];
        snprintf(pat, sizeof pat, "<%s name=\"%s\"", var_element, name);
        p = strstr(md, pat);
        if (!p) { fprintf(stderr, "no variable %s\n", name); exit(2); }
    }
    char pat[64];
    snprintf(pat, sizeof pat, " %s=\"", key);
    const char *q = strstr(p, pat);
    if (!q) { fprintf(stderr, "no %s\n", key); exit(2); }
    q += strlen(pat);
    size_t n = strcspn(q, "\"");
    if (n >= cap) n = cap - 1;
    memcpy(out, q, n);
    out[n] = 0;
}

#define SYM(T, name) T name = (T)dlsym(lib, #name); if (!name) { fprintf(stderr, "%s\n", #name); return 2; }
#define CHECK(e) do { Status s_ = (e); if (s_ != 0) { fprintf(stderr, "%s: %d\n", #e, s_); return 1; } } while (0)

/* The same two loops through the FMI 3.0 ABI. */
static int run3(void *lib, const char *md, int closed, int repeats, const char *res, bool events,
                double *checksum) {
    typedef void *Inst3;
    typedef void (*Log3)(void *, int, const char *, const char *);
    typedef Inst3 (*Instantiate)(const char *, const char *, const char *, bool, bool, bool, bool,
                                 const unsigned *, size_t, void *, Log3, void *);
    typedef Status (*Init)(Inst3, bool, double, double, bool, double);
    typedef Status (*Mode)(Inst3);
    typedef Status (*Get)(Inst3, const unsigned *, size_t, double *, size_t);
    typedef Status (*Set)(Inst3, const unsigned *, size_t, const double *, size_t);
    typedef Status (*Step)(Inst3, double, double, bool, bool *, bool *, bool *, double *);
    typedef void (*Free)(Inst3);
    SYM(Instantiate, fmi3InstantiateCoSimulation) SYM(Init, fmi3EnterInitializationMode)
    SYM(Mode, fmi3ExitInitializationMode) SYM(Get, fmi3GetFloat64) SYM(Set, fmi3SetFloat64)
    SYM(Step, fmi3DoStep) SYM(Free, fmi3FreeInstance)
    typedef Status (*Update)(Inst3, bool *, bool *, bool *, bool *, bool *, double *);
    SYM(Mode, fmi3EnterEventMode) SYM(Update, fmi3UpdateDiscreteStates) SYM(Mode, fmi3EnterStepMode)
    char token[128], buf[32];
    attr(md, NULL, "instantiationToken", token, sizeof token);
    attr(md, "f_sep", "valueReference", buf, sizeof buf);
    unsigned vr_fsep = (unsigned)atoi(buf);
    attr(md, "M_elev", "valueReference", buf, sizeof buf);
    unsigned vr_melev = (unsigned)atoi(buf);
    attr(md, "eta", "valueReference", buf, sizeof buf);
    unsigned vr_eta = (unsigned)atoi(buf);
    for (int r = 0; r < repeats; r++) {
        Inst3 c = fmi3InstantiateCoSimulation("cost", token, res, false, false, events, events,
                                              NULL, 0, NULL, NULL, NULL);
        if (!c) { fprintf(stderr, "fmi3InstantiateCoSimulation failed\n"); return 1; }
        CHECK(fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0));
        CHECK(fmi3ExitInitializationMode(c));
        if (events) { /* event mode after initialization */
            bool again = true, d1, d2, d3, next_defined;
            double next;
            while (again) {
                CHECK(fmi3UpdateDiscreteStates(c, &again, &d1, &d2, &d3, &next_defined, &next));
            }
            CHECK(fmi3EnterStepMode(c));
        }
        double base;
        CHECK(fmi3GetFloat64(c, &vr_melev, 1, &base, 1));
        const unsigned both[2] = {vr_fsep, vr_melev};
        bool handling, terminate, early;
        double last;
        double t0 = now_ns();
        CALLGRIND_TOGGLE_COLLECT;
        for (int k = 0; k < STEPS; k++) {
            double f_sep;
            int edge = pulse(k, &f_sep);
            if (closed) {
                double v[2] = {f_sep, moment(k, base)};
                CHECK(edge ? fmi3SetFloat64(c, both, 2, v, 2) : fmi3SetFloat64(c, &vr_melev, 1, &v[1], 1));
            } else if (edge) {
                CHECK(fmi3SetFloat64(c, &vr_fsep, 1, &f_sep, 1));
            }
            /* With events: a step that needs event handling is followed by event mode
             * (fmi3UpdateDiscreteStates until nothing is pending, no input changed) and,
             * after an early return, a step on to the grid point. */
            double t = k * 1e-3, t_end = t + 1e-3;
            CHECK(fmi3DoStep(c, t, 1e-3, true, &handling, &terminate, &early, &last));
            while (handling) {
                bool again = true, d1, d2, d3, next_defined;
                double next;
                CHECK(fmi3EnterEventMode(c));
                while (again) {
                    CHECK(fmi3UpdateDiscreteStates(c, &again, &d1, &d2, &d3, &next_defined, &next));
                }
                CHECK(fmi3EnterStepMode(c));
                handling = false;
                if (early && last < t_end) {
                    CHECK(fmi3DoStep(c, last, t_end - last, true, &handling, &terminate, &early, &last));
                }
            }
        }
        CALLGRIND_TOGGLE_COLLECT;
        double dt = now_ns() - t0;
        if (dt < best_ns) best_ns = dt;
        double eta;
        CHECK(fmi3GetFloat64(c, &vr_eta, 1, &eta, 1));
        *checksum += eta;
        fmi3FreeInstance(c);
    }
    return 0;
}

int main(int argc, char **argv) {
    if (argc < 5) {
        fprintf(stderr, "usage: %s LIB.so MODEL_DESCRIPTION.xml plain|closed|plain3|closed3 REPEATS [RESOURCE_DIR [events]]\n", argv[0]);
        return 2;
    }
    int closed = strncmp(argv[3], "closed", 6) == 0;
    int fmi3 = argv[3][strlen(argv[3]) - 1] == '3';
    int repeats = atoi(argv[4]);
    char resources[4096];
    snprintf(resources, sizeof resources, "file://%s", argc > 5 ? argv[5] : "resources");
    void *lib = dlopen(argv[1], RTLD_NOW);
    if (!lib) { fprintf(stderr, "%s\n", dlerror()); return 2; }
    if (fmi3) {
        var_element = "Float64";
        char res3[4096];
        snprintf(res3, sizeof res3, "%s/", argc > 5 ? argv[5] : "resources");
        char *md = slurp(argv[2]);
        double checksum = 0.0;
        int rc = run3(lib, md, closed, repeats, res3, argc > 6 && strcmp(argv[6], "events") == 0,
                      &checksum);
        if (rc == 0)
            printf("%s: %d x %d steps, final eta %.17g, best %.1f ns per step\n", argv[3], repeats, STEPS,
                   checksum / repeats, best_ns / STEPS);
        free(md);
        return rc;
    }
    typedef Component (*Inst)(const char *, int, const char *, const char *, const Callbacks *, int, int);
    typedef Status (*Setup)(Component, int, double, double, int, double);
    typedef Status (*Mode)(Component);
    typedef Status (*Real)(Component, const unsigned *, size_t, double *);
    typedef Status (*SetReal)(Component, const unsigned *, size_t, const double *);
    typedef Status (*Step)(Component, double, double, int);
    typedef void (*Free)(Component);
    SYM(Inst, fmi2Instantiate) SYM(Setup, fmi2SetupExperiment) SYM(Mode, fmi2EnterInitializationMode)
    SYM(Mode, fmi2ExitInitializationMode) SYM(Real, fmi2GetReal) SYM(SetReal, fmi2SetReal)
    SYM(Step, fmi2DoStep) SYM(Free, fmi2FreeInstance)

    char *md = slurp(argv[2]);
    char guid[128], buf[32];
    attr(md, NULL, "guid", guid, sizeof guid);
    attr(md, "f_sep", "valueReference", buf, sizeof buf);
    unsigned vr_fsep = (unsigned)atoi(buf);
    attr(md, "M_elev", "valueReference", buf, sizeof buf);
    unsigned vr_melev = (unsigned)atoi(buf);
    Callbacks cb = {logger, calloc, free, NULL, NULL};
    double checksum = 0.0;
    for (int r = 0; r < repeats; r++) {
        Component c = fmi2Instantiate("cost", 1, guid, resources, &cb, 0, 0);
        if (!c) { fprintf(stderr, "fmi2Instantiate failed\n"); return 1; }
        CHECK(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0));
        CHECK(fmi2EnterInitializationMode(c));
        CHECK(fmi2ExitInitializationMode(c));
        double base;
        CHECK(fmi2GetReal(c, &vr_melev, 1, &base));
        const unsigned both[2] = {vr_fsep, vr_melev};
        double t0 = now_ns();
        CALLGRIND_TOGGLE_COLLECT;
        for (int k = 0; k < STEPS; k++) {
            double f_sep;
            int edge = pulse(k, &f_sep);
            if (closed) {
                double v[2] = {f_sep, moment(k, base)};
                CHECK(edge ? fmi2SetReal(c, both, 2, v) : fmi2SetReal(c, &vr_melev, 1, &v[1]));
            } else if (edge) {
                CHECK(fmi2SetReal(c, &vr_fsep, 1, &f_sep));
            }
            CHECK(fmi2DoStep(c, k * 1e-3, 1e-3, 1));
        }
        CALLGRIND_TOGGLE_COLLECT;
        double dt = now_ns() - t0;
        if (dt < best_ns) best_ns = dt;
        double eta;
        unsigned vr_eta = 0;
        attr(md, "eta", "valueReference", buf, sizeof buf);
        vr_eta = (unsigned)atoi(buf);
        CHECK(fmi2GetReal(c, &vr_eta, 1, &eta));
        checksum += eta;
        fmi2FreeInstance(c);
    }
    printf("%s: %d x %d steps, final eta %.17g, best %.1f ns per step\n", argv[3], repeats, STEPS,
           checksum / repeats, best_ns / STEPS);
    free(md);
    return 0;
}
