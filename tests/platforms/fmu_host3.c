/* A minimal FMI 3.0 co-simulation master in C, with event mode and early return,
 * compiled natively (dlopen) and with mingw-w64 for Windows (LoadLibrary/GetProcAddress).
 * It runs the reference separation on one FMU binary and prints d_eta, v_s, t_L, t_exit
 * with %.17g, the number of early returns and the steps.
 *
 *   fmu_host3 LIBRARY RESOURCE_PATH TOKEN VR_T_trim VR_M_elev_trim VR_T_thrust VR_M_elev
 *             VR_f_sep VR_phase VR_d_eta VR_v_s VR_t_L VR_t_exit
 *
 * The value references come from the FMI 3.0 modelDescription.xml (the test reads them).
 * The scenario is fmu_host.c's: instantiate (eventModeUsed, earlyReturnAllowed),
 * enter/exit initialization (start 0), the event iteration, step mode, T_thrust =
 * T_trim and M_elev = M_elev_trim, then communication points k h, h = 1e-3, with
 * f_sep = 145600 N for k in [300, 360) and 0 otherwise, until phase == 2 and 0.3 s
 * more. A step that returns early is followed by Event Mode, fmi3UpdateDiscreteStates
 * until nothing is pending, Step Mode, and the rest of the interval. The FMI 3.0 types
 * are declared here as fmi3PlatformTypes.h and fmi3FunctionTypes.h define them. The
 * library is unloaded at the end, so that scripts/memcheck.sh can run one FMI 3.0
 * load/unload cycle under valgrind. */
#ifdef _WIN32
#define __USE_MINGW_ANSI_STDIO 1
#include <windows.h>
#else
#include <dlfcn.h>
#endif
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

typedef void *fmi3Instance;
typedef void *fmi3InstanceEnvironment;
typedef uint32_t fmi3ValueReference;
typedef double fmi3Float64;
typedef int32_t fmi3Int32;
typedef bool fmi3Boolean;
typedef const char *fmi3String;
typedef enum { fmi3OK, fmi3Warning, fmi3Discard, fmi3Error, fmi3Fatal } fmi3Status;
typedef void (*fmi3LogMessageCallback)(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String);
typedef void (*fmi3IntermediateUpdateCallback)(fmi3InstanceEnvironment, fmi3Float64, fmi3Boolean,
                                               fmi3Boolean, fmi3Boolean, fmi3Boolean,
                                               fmi3Boolean *, fmi3Float64 *);

typedef fmi3Instance (*Instantiate)(fmi3String, fmi3String, fmi3String, fmi3Boolean, fmi3Boolean,
                                    fmi3Boolean, fmi3Boolean, const fmi3ValueReference *, size_t,
                                    fmi3InstanceEnvironment, fmi3LogMessageCallback,
                                    fmi3IntermediateUpdateCallback);
typedef fmi3Status (*EnterInit)(fmi3Instance, fmi3Boolean, fmi3Float64, fmi3Float64, fmi3Boolean,
                                fmi3Float64);
typedef fmi3Status (*Instance)(fmi3Instance);
typedef void (*FreeInstance)(fmi3Instance);
typedef fmi3Status (*GetFloat64)(fmi3Instance, const fmi3ValueReference *, size_t, fmi3Float64 *,
                                 size_t);
typedef fmi3Status (*SetFloat64)(fmi3Instance, const fmi3ValueReference *, size_t,
                                 const fmi3Float64 *, size_t);
typedef fmi3Status (*GetInt32)(fmi3Instance, const fmi3ValueReference *, size_t, fmi3Int32 *,
                               size_t);
typedef fmi3Status (*UpdateDiscreteStates)(fmi3Instance, fmi3Boolean *, fmi3Boolean *,
                                           fmi3Boolean *, fmi3Boolean *, fmi3Boolean *,
                                           fmi3Float64 *);
typedef fmi3Status (*DoStep)(fmi3Instance, fmi3Float64, fmi3Float64, fmi3Boolean, fmi3Boolean *,
                             fmi3Boolean *, fmi3Boolean *, fmi3Float64 *);

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                   fmi3String message) {
    (void)env;
    fprintf(stderr, "[%d %s] %s\n", (int)status, category ? category : "", message ? message : "");
}

static void die(const char *what) {
    fprintf(stderr, "fmu_host3: %s\n", what);
    exit(1);
}

#ifdef _WIN32
static HMODULE lib;
static void *sym(const char *name) {
    FARPROC f = GetProcAddress(lib, name);
    if (!f) {
        fprintf(stderr, "fmu_host3: GetProcAddress(%s) failed: %lu\n", name, GetLastError());
        exit(1);
    }
    return (void *)f;
}
#else
static void *lib;
static void *sym(const char *name) {
    void *f = dlsym(lib, name);
    if (!f) {
        fprintf(stderr, "fmu_host3: dlsym(%s): %s\n", name, dlerror());
        exit(1);
    }
    return f;
}
#endif

#define CHECK(call) do { if ((call) != fmi3OK) die(#call " did not return fmi3OK"); } while (0)

int main(int argc, char **argv) {
    fmi3ValueReference vr[10];
    fmi3Instance c;
    fmi3Float64 trim[2], in[2], f, out[4], t = 0.0, last;
    fmi3Int32 phase;
    fmi3Boolean need, terminate_sim, early, pending, b1, b2, b3;
    fmi3Float64 next;
    const double h = 1e-3;
    long k, sep_k = -1, early_returns = 0;
    int i;

    if (argc != 14) die("usage: fmu_host3 LIBRARY RESOURCE_PATH TOKEN and ten value references");
    for (i = 0; i < 10; i++) {
        char *end;
        unsigned long v = strtoul(argv[4 + i], &end, 10);
        if (*end) die("a value reference is not a number");
        vr[i] = (fmi3ValueReference)v;
    }
#ifdef _WIN32
    lib = LoadLibraryA(argv[1]);
    if (!lib) {
        fprintf(stderr, "fmu_host3: LoadLibrary(%s) failed: %lu\n", argv[1], GetLastError());
        return 1;
    }
#else
    lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "fmu_host3: dlopen: %s\n", dlerror());
        return 1;
    }
#endif
    {
        Instantiate instantiate = (Instantiate)sym("fmi3InstantiateCoSimulation");
        EnterInit enter = (EnterInit)sym("fmi3EnterInitializationMode");
        Instance exit_init = (Instance)sym("fmi3ExitInitializationMode");
        Instance enter_event = (Instance)sym("fmi3EnterEventMode");
        Instance enter_step = (Instance)sym("fmi3EnterStepMode");
        Instance terminate = (Instance)sym("fmi3Terminate");
        FreeInstance free_instance = (FreeInstance)sym("fmi3FreeInstance");
        GetFloat64 get = (GetFloat64)sym("fmi3GetFloat64");
        SetFloat64 set = (SetFloat64)sym("fmi3SetFloat64");
        GetInt32 get_int32 = (GetInt32)sym("fmi3GetInt32");
        UpdateDiscreteStates update = (UpdateDiscreteStates)sym("fmi3UpdateDiscreteStates");
        DoStep do_step = (DoStep)sym("fmi3DoStep");

        c = instantiate("host3", argv[3], argv[2], false, false, true, true, NULL, 0, NULL, logger,
                        NULL);
        if (!c) die("fmi3InstantiateCoSimulation returned NULL");
        CHECK(enter(c, false, 0.0, 0.0, false, 0.0));
        CHECK(exit_init(c));
        do {
            CHECK(update(c, &pending, &terminate_sim, &b1, &b2, &b3, &next));
        } while (pending);
        CHECK(enter_step(c));
        CHECK(get(c, &vr[0], 2, trim, 2)); /* T_trim, M_elev_trim */
        in[0] = trim[0];
        in[1] = trim[1];
        CHECK(set(c, &vr[2], 2, in, 2)); /* T_thrust, M_elev */
        for (k = 0; k < 100000; k++) {
            double target = (double)(k + 1) * h;
            f = (k >= 300 && k < 360) ? 145600.0 : 0.0;
            CHECK(set(c, &vr[4], 1, &f, 1));
            for (;;) {
                CHECK(do_step(c, t, target - t, true, &need, &terminate_sim, &early, &last));
                if (terminate_sim) die("the FMU asked to terminate");
                if (need) {
                    CHECK(enter_event(c));
                    do {
                        CHECK(update(c, &pending, &terminate_sim, &b1, &b2, &b3, &next));
                    } while (pending);
                    CHECK(enter_step(c));
                }
                t = last;
                if (!early) break;
                early_returns++;
            }
            t = target;
            CHECK(get_int32(c, &vr[5], 1, &phase, 1));
            if (phase == 2 && sep_k < 0) sep_k = k + 1;
            if (sep_k >= 0 && k + 1 - sep_k >= 300) break;
        }
        if (sep_k < 0) die("the TMV never separated (phase 2)");
        CHECK(get(c, &vr[6], 4, out, 4)); /* d_eta, v_s, t_L, t_exit */
        printf("T_trim %.17g\nM_elev_trim %.17g\nd_eta %.17g\nv_s %.17g\nt_L %.17g\nt_exit %.17g\n",
               trim[0], trim[1], out[0], out[1], out[2], out[3]);
        printf("early_returns %ld\nsteps %ld\n", early_returns, k + 1);
        CHECK(terminate(c));
        free_instance(c);
    }
#ifdef _WIN32
    FreeLibrary(lib);
#else
    dlclose(lib);
#endif
    return 0;
}
