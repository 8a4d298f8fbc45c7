/* A minimal FMI 2.0 co-simulation master for Windows: loads the DLL given as argv[1] with
 * LoadLibrary, instantiates it with the GUID argv[2], steps it argv[3] times by argv[4] seconds
 * and prints "t y" after each step for output value reference argv[5]. */
#include <stdio.h>
#include <stdlib.h>
#include <windows.h>
typedef void *(*Instantiate)(const char *, int, const char *, const char *, const void *, int, int);
typedef int (*Setup)(void *, int, double, double, int, double);
typedef int (*Mode)(void *);
typedef int (*DoStep)(void *, double, double, int);
typedef int (*GetReal)(void *, const unsigned *, size_t, double *);
typedef void (*Free)(void *);
typedef struct { void *logger, *allocate, *free, *finished, *env; } Callbacks;
static FARPROC need(HMODULE dll, const char *name) {
    FARPROC f = GetProcAddress(dll, name);
    if (!f) { fprintf(stderr, "missing %s\n", name); exit(2); }
    return f;
}
int main(int argc, char **argv) {
    if (argc != 6) { fprintf(stderr, "usage: win_master DLL GUID STEPS H VR\n"); return 2; }
    HMODULE dll = LoadLibraryA(argv[1]);
    if (!dll) { fprintf(stderr, "LoadLibrary(%s) failed: %lu\n", argv[1], GetLastError()); return 2; }
    Callbacks cb = {0};
    void *c = ((Instantiate)need(dll, "fmi2Instantiate"))("lag", 1, argv[2], "file:///C:/fmu/resources", &cb, 0, 0);
    if (!c) { fprintf(stderr, "fmi2Instantiate failed\n"); return 1; }
    int steps = atoi(argv[3]);
    double h = atof(argv[4]), t = 0.0, y = 0.0;
    unsigned vr = (unsigned)atoi(argv[5]);
    if (((Setup)need(dll, "fmi2SetupExperiment"))(c, 0, 0.0, 0.0, 0, 0.0) || ((Mode)need(dll, "fmi2EnterInitializationMode"))(c)
        || ((Mode)need(dll, "fmi2ExitInitializationMode"))(c)) { fprintf(stderr, "initialisation failed\n"); return 1; }
    for (int k = 0; k < steps; k++) {
        if (((DoStep)need(dll, "fmi2DoStep"))(c, t, h, 1)) { fprintf(stderr, "fmi2DoStep failed\n"); return 1; }
        t = (k + 1) * h;
        if (((GetReal)need(dll, "fmi2GetReal"))(c, &vr, 1, &y)) { fprintf(stderr, "fmi2GetReal failed\n"); return 1; }
        printf("%.17g %.17g\n", t, y);
    }
    ((Mode)need(dll, "fmi2Terminate"))(c);
    ((Free)need(dll, "fmi2FreeInstance"))(c);
    FreeLibrary(dll);
    return 0;
}
