/* A minimal FMI 2.0 co-simulation master in C, compiled natively (dlopen) and with
 * mingw-w64 for Windows (LoadLibrary/GetProcAddress), which runs the reference
 * separation on one FMU binary and prints d_eta, v_s and t_L with %.17g.
 *
 *   fmu_host LIBRARY RESOURCE_URI GUID VR_T_trim VR_M_elev_trim VR_T_thrust VR_M_elev
 *            VR_f_sep VR_phase VR_d_eta VR_v_s VR_t_L
 *
 * The value references come from modelDescription.xml (the test reads them). The
 * scenario: instantiate, setupExperiment(start 0), enter/exit initialization, set
 * T_thrust = T_trim and M_elev = M_elev_trim, then steps of h = 1e-3 with
 * f_sep = 145600 N for steps k in [300, 360) and 0 otherwise, until phase == 2 and
 * 0.3 s more. The FMI types are declared here as fmi2TypesPlatform.h and
 * fmi2FunctionTypes.h define them. */
#ifdef _WIN32
#define __USE_MINGW_ANSI_STDIO 1
#include <windows.h>
#else
#include <dlfcn.h>
#endif
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef const char *fmi2String;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef struct {
    void (*logger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

typedef fmi2Component (*Instantiate)(fmi2String, fmi2Type, fmi2String, fmi2String,
                                     const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
typedef fmi2Status (*SetupExperiment)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real,
                                      fmi2Boolean, fmi2Real);
typedef fmi2Status (*Component)(fmi2Component);
typedef void (*FreeInstance)(fmi2Component);
typedef fmi2Status (*GetReal)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Real *);
typedef fmi2Status (*SetReal)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Real *);
typedef fmi2Status (*GetInteger)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Integer *);
typedef fmi2Status (*DoStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    va_list ap;
    (void)env;
    fprintf(stderr, "[%s %d %s] ", name ? name : "", (int)status, category ? category : "");
    va_start(ap, message);
    vfprintf(stderr, message ? message : "", ap);
    va_end(ap);
    fputc('\n', stderr);
}

static void die(const char *what) {
    fprintf(stderr, "fmu_host: %s\n", what);
    exit(1);
}

#ifdef _WIN32
static HMODULE lib;
static void *sym(const char *name) {
    FARPROC f = GetProcAddress(lib, name);
    if (!f) {
        fprintf(stderr, "fmu_host: GetProcAddress(%s) failed: %lu\n", name, GetLastError());
        exit(1);
    }
    return (void *)f;
}
#else
static void *lib;
static void *sym(const char *name) {
    void *f = dlsym(lib, name);
    if (!f) {
        fprintf(stderr, "fmu_host: dlsym(%s): %s\n", name, dlerror());
        exit(1);
    }
    return f;
}
#endif

#define CHECK(call) do { if ((call) != fmi2OK) die(#call " did not return fmi2OK"); } while (0)

int main(int argc, char **argv) {
    fmi2ValueReference vr[10];
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2Component c;
    fmi2Real trim[2], in[2], f, out[3];
    fmi2Integer phase;
    const double h = 1e-3;
    long k, sep_k = -1;
    int i;

    if (argc != 13) die("usage: fmu_host LIBRARY RESOURCE_URI GUID and nine value references");
    for (i = 0; i < 9; i++) {
        char *end;
        unsigned long v = strtoul(argv[4 + i], &end, 10);
        if (*end) die("a value reference is not a number");
        vr[i] = (fmi2ValueReference)v;
    }
#ifdef _WIN32
    lib = LoadLibraryA(argv[1]);
    if (!lib) {
        fprintf(stderr, "fmu_host: LoadLibrary(%s) failed: %lu\n", argv[1], GetLastError());
        return 1;
    }
#else
    lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "fmu_host: dlopen: %s\n", dlerror());
        return 1;
    }
#endif
    {
        Instantiate instantiate = (Instantiate)sym("fmi2Instantiate");
        SetupExperiment setup = (SetupExperiment)sym("fmi2SetupExperiment");
        Component enter = (Component)sym("fmi2EnterInitializationMode");
        Component exit_init = (Component)sym("fmi2ExitInitializationMode");
        Component terminate = (Component)sym("fmi2Terminate");
        FreeInstance free_instance = (FreeInstance)sym("fmi2FreeInstance");
        GetReal get_real = (GetReal)sym("fmi2GetReal");
        SetReal set_real = (SetReal)sym("fmi2SetReal");
        GetInteger get_integer = (GetInteger)sym("fmi2GetInteger");
        DoStep do_step = (DoStep)sym("fmi2DoStep");

        c = instantiate("host", fmi2CoSimulation, argv[3], argv[2], &cb, 0, 0);
        if (!c) die("fmi2Instantiate returned NULL");
        CHECK(setup(c, 0, 0.0, 0.0, 0, 0.0));
        CHECK(enter(c));
        CHECK(exit_init(c));
        CHECK(get_real(c, &vr[0], 2, trim)); /* T_trim, M_elev_trim */
        in[0] = trim[0];
        in[1] = trim[1];
        CHECK(set_real(c, &vr[2], 2, in)); /* T_thrust, M_elev */
        for (k = 0; k < 100000; k++) {
            f = (k >= 300 && k < 360) ? 145600.0 : 0.0;
            CHECK(set_real(c, &vr[4], 1, &f));
            CHECK(do_step(c, (double)k * h, h, 1));
            CHECK(get_integer(c, &vr[5], 1, &phase));
            if (phase == 2 && sep_k < 0) sep_k = k + 1;
            if (sep_k >= 0 && k + 1 - sep_k >= 300) break;
        }
        if (sep_k < 0) die("the TMV never separated (phase 2)");
        CHECK(get_real(c, &vr[6], 3, out)); /* d_eta, v_s, t_L */
        printf("T_trim %.17g\nM_elev_trim %.17g\nd_eta %.17g\nv_s %.17g\nt_L %.17g\n", trim[0],
               trim[1], out[0], out[1], out[2]);
        printf("steps %ld\n", k + 1);
        CHECK(terminate(c));
        free_instance(c);
    }
    return 0;
}
