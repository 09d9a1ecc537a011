/* A small FMI 3.0 importer for tests/python/test_fmi3.py: flies the controller and plant FMUs'
 * FMI 3.0 libraries in the Gauss-Seidel closed loop of scripts/quadsim/master.py and prints
 * every Float64 output after the last step as its bits. Built from this one source for
 * x86_64-linux (run natively) and aarch64-linux (run under qemu-aarch64), so the two
 * architectures' libraries can be compared bit for bit.
 *
 * Input (one directive per line):
 *   fmu NAME TOKEN            controller or plant, with its instantiation token
 *   library PATH              the FMU's shared library (binaries/<tuple>/<id>.so)
 *   start F|I|E|B VR VALUE    a start value: Float64 as 16 hex digits of its bits, Int32,
 *                             Enumeration (set with fmi3SetInt64) and Boolean (0/1) in decimal
 *   output VR                 a Float64 output printed at the end
 *   connect FROM VR TO VR     plant -> controller or controller -> plant
 *   run START_BITS H_BITS N   N macro steps of H from START
 * Output: "real NAME final VR BITS" lines, then "summary OK FAIL".
 */
#include <dlfcn.h>
#include <inttypes.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3FunctionTypes.h"

#define MAX_VARS 256
#define MAX_LINE 4096

typedef struct {
    char type;
    fmi3ValueReference vr;
    double real;
    long integer;
} Start;

typedef struct {
    void *lib;
    fmi3InstantiateCoSimulationTYPE *instantiate;
    fmi3FreeInstanceTYPE *freeInstance;
    fmi3EnterInitializationModeTYPE *enterInitializationMode;
    fmi3ExitInitializationModeTYPE *exitInitializationMode;
    fmi3TerminateTYPE *terminate;
    fmi3GetFloat64TYPE *getFloat64;
    fmi3SetFloat64TYPE *setFloat64;
    fmi3SetInt32TYPE *setInt32;
    fmi3SetInt64TYPE *setInt64;
    fmi3SetBooleanTYPE *setBoolean;
    fmi3DoStepTYPE *doStep;
} Api;

typedef struct {
    char name[32];
    char token[128];
    char library[MAX_LINE];
    Start starts[MAX_VARS];
    size_t n_starts;
    fmi3ValueReference outputs[MAX_VARS];
    size_t n_outputs;
    Api api;
} Fmu;

typedef struct {
    Fmu fmus[2];
    size_t n_fmus;
    fmi3ValueReference p_out[MAX_VARS], c_in[MAX_VARS], c_out[MAX_VARS], p_in[MAX_VARS];
    size_t n_pc, n_cp;
    double start, h;
    long n_steps;
    int has_run;
} Spec;

static int n_ok, n_fail;

static void check(int passed, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    printf("%s ", passed ? "ok" : "fail");
    vprintf(fmt, ap);
    printf("\n");
    va_end(ap);
    if (passed) n_ok++;
    else n_fail++;
}

static uint64_t bits_of(double x) {
    uint64_t u;
    memcpy(&u, &x, sizeof u);
    return u;
}

static int parse_bits(const char *s, double *out) {
    char *end;
    uint64_t u;
    if (strlen(s) != 16) return 0;
    u = strtoull(s, &end, 16);
    if (*end) return 0;
    memcpy(out, &u, sizeof u);
    return 1;
}

static int parse_int(const char *s, long *out) {
    char *end;
    *out = strtol(s, &end, 10);
    return *s && !*end;
}

static int fail_input(const char *path, int line, const char *what) {
    fprintf(stderr, "loop3: %s:%d: %s.\n", path, line, what);
    return 0;
}

static int read_spec(const char *path, Spec *spec) {
    FILE *f = fopen(path, "r");
    char line[MAX_LINE];
    int lineno = 0;
    Fmu *cur = NULL;
    if (!f) {
        fprintf(stderr, "loop3: cannot open the input file %s.\n", path);
        return 0;
    }
    while (fgets(line, sizeof line, f)) {
        char *tok[6] = {0};
        int n = 0;
        size_t len = strlen(line);
        lineno++;
        while (len && (line[len - 1] == '\n' || line[len - 1] == '\r')) line[--len] = 0;
        if (len == 0 || line[0] == '#') continue;
        for (char *t = strtok(line, " \t"); t && n < 6; t = strtok(NULL, " \t")) tok[n++] = t;
        if (strcmp(tok[0], "fmu") == 0) {
            if (n != 3 || spec->n_fmus >= 2) return fail_input(path, lineno, "fmu takes NAME TOKEN, at most twice");
            cur = &spec->fmus[spec->n_fmus++];
            snprintf(cur->name, sizeof cur->name, "%s", tok[1]);
            snprintf(cur->token, sizeof cur->token, "%s", tok[2]);
        } else if (strcmp(tok[0], "run") == 0) {
            if (n != 4 || !parse_bits(tok[1], &spec->start) || !parse_bits(tok[2], &spec->h) ||
                !parse_int(tok[3], &spec->n_steps) || spec->n_steps < 1)
                return fail_input(path, lineno, "run takes START_BITS H_BITS N");
            spec->has_run = 1;
        } else if (strcmp(tok[0], "connect") == 0) {
            long a, b;
            if (n != 5 || !parse_int(tok[2], &a) || !parse_int(tok[4], &b) || spec->n_pc >= MAX_VARS ||
                spec->n_cp >= MAX_VARS)
                return fail_input(path, lineno, "connect takes FROM VR TO VR");
            if (strcmp(tok[1], "plant") == 0) {
                spec->p_out[spec->n_pc] = (fmi3ValueReference)a;
                spec->c_in[spec->n_pc++] = (fmi3ValueReference)b;
            } else {
                spec->c_out[spec->n_cp] = (fmi3ValueReference)a;
                spec->p_in[spec->n_cp++] = (fmi3ValueReference)b;
            }
        } else if (!cur) {
            return fail_input(path, lineno, "a directive before the first fmu line");
        } else if (strcmp(tok[0], "library") == 0 && n == 2) {
            snprintf(cur->library, sizeof cur->library, "%s", tok[1]);
        } else if (strcmp(tok[0], "start") == 0) {
            Start *s = &cur->starts[cur->n_starts];
            long vr;
            if (n != 4 || cur->n_starts >= MAX_VARS || !parse_int(tok[2], &vr) || strlen(tok[1]) != 1)
                return fail_input(path, lineno, "start takes F|I|E|B VR VALUE");
            s->type = tok[1][0];
            s->vr = (fmi3ValueReference)vr;
            if (s->type == 'F' ? !parse_bits(tok[3], &s->real) : !parse_int(tok[3], &s->integer))
                return fail_input(path, lineno, "a Float64 start value is 16 hex digits, the others decimal");
            cur->n_starts++;
        } else if (strcmp(tok[0], "output") == 0) {
            long vr;
            if (n != 2 || cur->n_outputs >= MAX_VARS || !parse_int(tok[1], &vr))
                return fail_input(path, lineno, "output takes VR");
            cur->outputs[cur->n_outputs++] = (fmi3ValueReference)vr;
        } else {
            return fail_input(path, lineno, "unknown directive");
        }
    }
    fclose(f);
    if (spec->n_fmus != 2 || !spec->has_run || !spec->n_pc || !spec->n_cp) {
        fprintf(stderr, "loop3: %s needs two fmus, connections both ways and a run line.\n", path);
        return 0;
    }
    return 1;
}

static void log_message(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message) {
    fprintf(stderr, "%s [%d] %s: %s\n", (const char *)env, (int)status, category, message);
}

static int load(Fmu *fmu) {
    Api *a = &fmu->api;
    a->lib = dlopen(fmu->library, RTLD_NOW | RTLD_LOCAL);
    if (!a->lib) {
        fprintf(stderr, "loop3: cannot load %s: %s\n", fmu->library, dlerror());
        return 0;
    }
#define LOAD(field, name)                                                                           \
    if (!(*(void **)&a->field = dlsym(a->lib, name))) {                                             \
        fprintf(stderr, "loop3: %s does not export %s.\n", fmu->library, name);                     \
        return 0;                                                                                   \
    }
    LOAD(instantiate, "fmi3InstantiateCoSimulation")
    LOAD(freeInstance, "fmi3FreeInstance")
    LOAD(enterInitializationMode, "fmi3EnterInitializationMode")
    LOAD(exitInitializationMode, "fmi3ExitInitializationMode")
    LOAD(terminate, "fmi3Terminate")
    LOAD(getFloat64, "fmi3GetFloat64")
    LOAD(setFloat64, "fmi3SetFloat64")
    LOAD(setInt32, "fmi3SetInt32")
    LOAD(setInt64, "fmi3SetInt64")
    LOAD(setBoolean, "fmi3SetBoolean")
    LOAD(doStep, "fmi3DoStep")
#undef LOAD
    return 1;
}

static fmi3Status set_starts(const Fmu *fmu, fmi3Instance c) {
    fmi3Status st = fmi3OK;
    for (size_t i = 0; i < fmu->n_starts && st == fmi3OK; i++) {
        const Start *s = &fmu->starts[i];
        if (s->type == 'F') {
            st = fmu->api.setFloat64(c, &s->vr, 1, &s->real, 1);
        } else if (s->type == 'I') {
            fmi3Int32 v = (fmi3Int32)s->integer;
            st = fmu->api.setInt32(c, &s->vr, 1, &v, 1);
        } else if (s->type == 'E') {
            fmi3Int64 v = (fmi3Int64)s->integer;
            st = fmu->api.setInt64(c, &s->vr, 1, &v, 1);
        } else {
            fmi3Boolean v = s->integer != 0;
            st = fmu->api.setBoolean(c, &s->vr, 1, &v, 1);
        }
    }
    return st;
}

int main(int argc, char **argv) {
    static Spec spec;
    double to_c[MAX_VARS], to_p[MAX_VARS];
    if (argc != 2) {
        fprintf(stderr, "usage: loop3 SPEC\n");
        return 2;
    }
    if (!read_spec(argv[1], &spec)) return 2;
    Fmu *cf = &spec.fmus[0], *pf = &spec.fmus[1];
    if (strcmp(cf->name, "controller") != 0) cf = &spec.fmus[1], pf = &spec.fmus[0];
    if (!load(cf) || !load(pf)) return 1;
    const Api *ca = &cf->api, *pa = &pf->api;
    fmi3Instance c = ca->instantiate("controller", cf->token, "", fmi3False, fmi3False, fmi3False, fmi3False, NULL, 0,
                                     "controller", log_message, NULL);
    fmi3Instance p = pa->instantiate("plant", pf->token, "", fmi3False, fmi3False, fmi3False, fmi3False, NULL, 0,
                                     "plant", log_message, NULL);
    check(c && p, "controller and plant: fmi3InstantiateCoSimulation returns instances");
    if (!c || !p) return 1;
    double stop = spec.start + (double)spec.n_steps * spec.h;
    fmi3Status st = set_starts(cf, c);
    if (st == fmi3OK) st = set_starts(pf, p);
    check(st == fmi3OK, "controller and plant: the start values are accepted (%d)", (int)st);
    if (st == fmi3OK) st = ca->enterInitializationMode(c, fmi3False, 0.0, spec.start, fmi3True, stop);
    if (st == fmi3OK) st = pa->enterInitializationMode(p, fmi3False, 0.0, spec.start, fmi3True, stop);
    if (st == fmi3OK) st = ca->exitInitializationMode(c);
    if (st == fmi3OK) st = pa->exitInitializationMode(p);
    check(st == fmi3OK, "controller and plant: initialization returns fmi3OK (%d)", (int)st);
    if (st != fmi3OK) return 1;
    long k, failed = -1;
    for (k = 0; k < spec.n_steps; k++) {
        double t = spec.start + (double)k * spec.h, last;
        fmi3Boolean ev, term, early;
        fmi3Status s = pa->getFloat64(p, spec.p_out, spec.n_pc, to_c, spec.n_pc);
        s |= ca->setFloat64(c, spec.c_in, spec.n_pc, to_c, spec.n_pc);
        s |= ca->doStep(c, t, spec.h, fmi3True, &ev, &term, &early, &last);
        s |= ca->getFloat64(c, spec.c_out, spec.n_cp, to_p, spec.n_cp);
        s |= pa->setFloat64(p, spec.p_in, spec.n_cp, to_p, spec.n_cp);
        s |= pa->doStep(p, t, spec.h, fmi3True, &ev, &term, &early, &last);
        if (s > fmi3Warning || ev || term || early) {
            failed = k;
            break;
        }
    }
    check(failed < 0, "controller and plant: %ld macro steps return fmi3OK (first failed step: %ld)", spec.n_steps,
          failed);
    for (int u = 0; u < 2; u++) {
        Fmu *f = u == 0 ? pf : cf;
        fmi3Instance inst = u == 0 ? p : c;
        for (size_t j = 0; j < f->n_outputs; j++) {
            double v = 0;
            st = f->api.getFloat64(inst, &f->outputs[j], 1, &v, 1);
            if (st != fmi3OK) check(0, "%s: fmi3GetFloat64 of output %u returns %d", f->name, (unsigned)f->outputs[j], (int)st);
            printf("real %s final %u %016" PRIx64 "\n", f->name, (unsigned)f->outputs[j], bits_of(v));
        }
    }
    st = ca->terminate(c);
    if (st == fmi3OK) st = pa->terminate(p);
    check(st == fmi3OK, "controller and plant: fmi3Terminate returns fmi3OK (%d)", (int)st);
    ca->freeInstance(c);
    pa->freeInstance(p);
    printf("summary %d %d\n", n_ok, n_fail);
    return n_fail ? 1 : 0;
}
