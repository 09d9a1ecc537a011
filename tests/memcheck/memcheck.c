/* An importer written in C, for valgrind's memcheck: instantiates, steps, serializes, restores
 * and frees an FMU many times. Usage: memcheck LIBRARY.so MODEL_DESCRIPTION.xml ROUNDS
 * Exit code 0 when every call returned what it should. */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Boolean;
typedef int fmi2Status;
typedef const char *fmi2String;
typedef struct {
    void (*logger)(void *, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, fmi2Status);
    void *componentEnvironment;
} fmi2CallbackFunctions;

static int messages = 0;
static void logger(void *env, fmi2String name, fmi2Status status, fmi2String category, fmi2String fmt, ...) {
    char buf[4096];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    (void)env; (void)name; (void)category;
    if (status > 3) fprintf(stderr, "[%d] %s\n", status, buf);
    messages++;
}

#define LOAD(name) name##_t name = (name##_t)dlsym(lib, #name); if (!name) { fprintf(stderr, "missing %s\n", #name); return 2; }
typedef fmi2Component (*fmi2Instantiate_t)(fmi2String, int, fmi2String, fmi2String, const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
typedef void (*fmi2FreeInstance_t)(fmi2Component);
typedef fmi2Status (*fmi2SetupExperiment_t)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
typedef fmi2Status (*fmi2EnterInitializationMode_t)(fmi2Component);
typedef fmi2Status (*fmi2ExitInitializationMode_t)(fmi2Component);
typedef fmi2Status (*fmi2Terminate_t)(fmi2Component);
typedef fmi2Status (*fmi2Reset_t)(fmi2Component);
typedef fmi2Status (*fmi2DoStep_t)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
typedef fmi2Status (*fmi2SetReal_t)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Real *);
typedef fmi2Status (*fmi2GetReal_t)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Real *);
typedef fmi2Status (*fmi2GetFMUstate_t)(fmi2Component, fmi2FMUstate *);
typedef fmi2Status (*fmi2SetFMUstate_t)(fmi2Component, fmi2FMUstate);
typedef fmi2Status (*fmi2FreeFMUstate_t)(fmi2Component, fmi2FMUstate *);
typedef fmi2Status (*fmi2SerializedFMUstateSize_t)(fmi2Component, fmi2FMUstate, size_t *);
typedef fmi2Status (*fmi2SerializeFMUstate_t)(fmi2Component, fmi2FMUstate, char *, size_t);
typedef fmi2Status (*fmi2DeSerializeFMUstate_t)(fmi2Component, const char *, size_t, fmi2FMUstate *);

static char *read_guid(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    static char text[1 << 20];
    size_t n = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[n] = 0;
    char *g = strstr(text, "guid=\"");
    if (!g) return NULL;
    g += 6;
    char *end = strchr(g, '"');
    if (!end) return NULL;
    *end = 0;
    return g;
}

#define CHECK(call, want) do { int s_ = (call); if (s_ != (want)) { fprintf(stderr, "%s returned %d, expected %d (round %d)\n", #call, s_, want, round); return 1; } } while (0)

int main(int argc, char **argv) {
    if (argc != 4) { fprintf(stderr, "usage: memcheck LIBRARY.so MODEL_DESCRIPTION.xml ROUNDS\n"); return 2; }
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "%s\n", dlerror()); return 2; }
    char *guid = read_guid(argv[2]);
    if (!guid) { fprintf(stderr, "no guid in %s\n", argv[2]); return 2; }
    int rounds = atoi(argv[3]);
    LOAD(fmi2Instantiate) LOAD(fmi2FreeInstance) LOAD(fmi2SetupExperiment) LOAD(fmi2EnterInitializationMode)
    LOAD(fmi2ExitInitializationMode) LOAD(fmi2Terminate) LOAD(fmi2Reset) LOAD(fmi2DoStep) LOAD(fmi2SetReal)
    LOAD(fmi2GetReal) LOAD(fmi2GetFMUstate) LOAD(fmi2SetFMUstate) LOAD(fmi2FreeFMUstate)
    LOAD(fmi2SerializedFMUstateSize) LOAD(fmi2SerializeFMUstate) LOAD(fmi2DeSerializeFMUstate)
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    for (int round = 0; round < rounds; round++) {
        fmi2Component c = fmi2Instantiate("memcheck", 1, guid, "file:///tmp", &cb, 0, round % 2);
        if (!c) { fprintf(stderr, "fmi2Instantiate returned NULL\n"); return 1; }
        /* Wrong calls must fail cleanly, without leaking: a step before initialization. */
        CHECK(fmi2DoStep(c, 0.0, 1e-3, 0), 3);
        CHECK(fmi2Reset(c), 0);
        CHECK(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), 0);
        CHECK(fmi2EnterInitializationMode(c), 0);
        CHECK(fmi2ExitInitializationMode(c), 0);
        fmi2ValueReference vr[4] = {0, 1, 2, 3};
        fmi2Real out[4];
        double t = 0.0;
        fmi2FMUstate s = NULL, s2 = NULL;
        for (int k = 0; k < 200; k++) {
            if (k == 100) {
                CHECK(fmi2GetFMUstate(c, &s), 0);
                size_t n = 0;
                CHECK(fmi2SerializedFMUstateSize(c, s, &n), 0);
                char *buf = malloc(n);
                CHECK(fmi2SerializeFMUstate(c, s, buf, n), 0);
                CHECK(fmi2DeSerializeFMUstate(c, buf, n, &s2), 0);
                free(buf);
            }
            CHECK(fmi2DoStep(c, t, 1e-3, 0), 0);
            t += 1e-3;
            CHECK(fmi2GetReal(c, vr, 4, out), 0);
        }
        CHECK(fmi2SetFMUstate(c, s2), 0);
        CHECK(fmi2FreeFMUstate(c, &s), 0);
        CHECK(fmi2FreeFMUstate(c, &s2), 0);
        CHECK(fmi2Terminate(c), 0);
        fmi2FreeInstance(c);
    }
    dlclose(lib);
    printf("%d rounds, %d log messages\n", rounds, messages);
    return 0;
}
