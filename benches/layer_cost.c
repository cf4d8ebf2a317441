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
 * Only the step loops are counted: callgrind's collection is switched on around them
 * (CALLGRIND_TOGGLE_COLLECT; run with --collect-atstart=no), so instantiation and
 * initialisation stay out, and instructions / (REPEATS * 830) is the cost of one step.
 *
 *   cc -O2 -o target/layer_cost benches/layer_cost.c -ldl
 *   valgrind --tool=callgrind --collect-atstart=no target/layer_cost \
 *       target/release/libuuv_tmv_fmu.so modelDescription/UuvTmvSeparation.xml closed 1 \
 *       "$PWD/resources"
 */
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <valgrind/callgrind.h>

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

/* The attribute `key` of the ScalarVariable named `name` (or of the root when name is
 * NULL), copied into out. */
static void attr(const char *md, const char *name, const char *key, char *out, size_t cap) {
    const char *p = md;
    if (name) {
        char pat[128];
        snprintf(pat, sizeof pat, "<ScalarVariable name=\"%s\"", name);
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

int main(int argc, char **argv) {
    if (argc < 5) {
        fprintf(stderr, "usage: %s LIB.so MODEL_DESCRIPTION.xml plain|closed REPEATS [RESOURCE_DIR]\n", argv[0]);
        return 2;
    }
    int closed = strcmp(argv[3], "closed") == 0;
    int repeats = atoi(argv[4]);
    char resources[4096];
    snprintf(resources, sizeof resources, "file://%s", argc > 5 ? argv[5] : "resources");
    void *lib = dlopen(argv[1], RTLD_NOW);
    if (!lib) { fprintf(stderr, "%s\n", dlerror()); return 2; }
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
        CALLGRIND_TOGGLE_COLLECT;
        for (int k = 0; k < 830; k++) {
            int edge = k == 300 || k == 360;
            double f_sep = (k >= 300 && k < 360) ? 145600.0 : 0.0;
            if (closed) {
                double v[2] = {f_sep, base + (k % 2 == 0 ? 5.0 : -5.0)};
                CHECK(edge ? fmi2SetReal(c, both, 2, v) : fmi2SetReal(c, &vr_melev, 1, &v[1]));
            } else if (edge) {
                CHECK(fmi2SetReal(c, &vr_fsep, 1, &f_sep));
            }
            CHECK(fmi2DoStep(c, k * 1e-3, 1e-3, 1));
        }
        CALLGRIND_TOGGLE_COLLECT;
        double eta;
        unsigned vr_eta = 0;
        attr(md, "eta", "valueReference", buf, sizeof buf);
        vr_eta = (unsigned)atoi(buf);
        CHECK(fmi2GetReal(c, &vr_eta, 1, &eta));
        checksum += eta;
        fmi2FreeInstance(c);
    }
    printf("%s: %d x 830 steps, final eta %.17g\n", argv[3], repeats, checksum / repeats);
    free(md);
    return 0;
}
