/*
 * The physics step kernel in C: a line-for-line translation of sitl/physics/kernel.py
 * (rotor lag solved exactly, rotor wrench, rigid-body derivative, RK4, quaternion
 * renormalisation).  kernel.py is the reference and the documentation; this file only
 * makes it fast.  tests/unit/test_kernel.py checks that both give the same step.
 *
 * rk4_step(x: 13 floats, w0: 4, cmd: 4, e: 9, dt: float, c: 44) -> 17-tuple
 * rk4_steps(x, w0, cmd, e, dt, c, n) -> (17-tuple, steps taken)
 * specific_force(x: 13 floats, w: 4, e: 9, c: 44) -> 3-tuple
 * (see kernel.py for the meaning of each element and the constants layout).
 *
 * Built as an optional extension (pyproject.toml): without a C compiler the package
 * still installs and runs the interpreted kernel.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>

#include "_read_floats.h"
#include "physics/_kernel_core.h"

static PyObject *state_tuple(const double *x, const double *w)
{
    PyObject *out = PyTuple_New(17);
    if (out == NULL)
        return NULL;
    for (int i = 0; i < 13; i++) PyTuple_SET_ITEM(out, i, PyFloat_FromDouble(x[i]));
    for (int i = 0; i < 4; i++) PyTuple_SET_ITEM(out, 13 + i, PyFloat_FromDouble(w[i]));
    return out;
}

static PyObject *rk4_step(PyObject *self, PyObject *args)
{
    PyObject *xo, *w0o, *cmdo, *eo, *co;
    double dt;
    double x[13], w[4], cmd[4], e[N_EXTERNAL], c[N_CONSTANTS];
    if (!PyArg_ParseTuple(args, "OOOOdO", &xo, &w0o, &cmdo, &eo, &dt, &co))
        return NULL;
    if (read_floats(xo, x, 13, "x") || read_floats(w0o, w, 4, "w0") || read_floats(cmdo, cmd, 4, "cmd")
        || read_floats(eo, e, N_EXTERNAL, "e") || read_floats(co, c, N_CONSTANTS, "constants"))
        return NULL;
    step_once(x, w, cmd, e, dt, c);
    return state_tuple(x, w);
}

static PyObject *rk4_steps(PyObject *self, PyObject *args)
{
    PyObject *xo, *w0o, *cmdo, *eo, *co;
    double dt;
    long n;
    double x[13], w[4], cmd[4], e[N_EXTERNAL], c[N_CONSTANTS];
    if (!PyArg_ParseTuple(args, "OOOOdOl", &xo, &w0o, &cmdo, &eo, &dt, &co, &n))
        return NULL;
    if (read_floats(xo, x, 13, "x") || read_floats(w0o, w, 4, "w0") || read_floats(cmdo, cmd, 4, "cmd")
        || read_floats(eo, e, N_EXTERNAL, "e") || read_floats(co, c, N_CONSTANTS, "constants"))
        return NULL;
    long k = 0;
    while (k < n) {
        step_once(x, w, cmd, e, dt, c);
        k++;
        double sum = 0.0;
        for (int i = 0; i < 13; i++) sum += x[i];
        for (int i = 0; i < 4; i++) sum += w[i];
        /* Stop where the caller must look: the ground reached, or the state not finite. */
        if (x[2] >= 0.0 || !isfinite(sum))
            break;
    }
    PyObject *state = state_tuple(x, w);
    if (state == NULL)
        return NULL;
    return Py_BuildValue("(Nl)", state, k);
}

static PyObject *specific_force(PyObject *self, PyObject *args)
{
    PyObject *xo, *wo, *eo, *co;
    double x[13], w[4], e[N_EXTERNAL], c[N_CONSTANTS], f[9];
    if (!PyArg_ParseTuple(args, "OOOO", &xo, &wo, &eo, &co))
        return NULL;
    if (read_floats(xo, x, 13, "x") || read_floats(wo, w, 4, "w") || read_floats(eo, e, N_EXTERNAL, "e")
        || read_floats(co, c, N_CONSTANTS, "constants"))
        return NULL;
    wrench(w[0], w[1], w[2], w[3], c, e, f);
    if (c[35] != 0.0)
        drag(x, f, e, c, f);
    return Py_BuildValue("(ddd)", f[0] * c[0], f[1] * c[0], f[2] * c[0]);
}

/* physics/wind.py profile_scale */
static double profile_scale(int kind, double altitude, double ref_alt, double coef)
{
    double h = 0.0 > altitude ? 0.0 : altitude;
    if (kind == 0) /* PROFILE_SQUARE_LAW */
        return ref_alt > 0 && h < ref_alt ? sqrt(h / ref_alt) : 1.0;
    if (kind == 2) { /* PROFILE_LINEAR */
        double s = 1.0 + coef * (h - ref_alt);
        return s > 0.0 ? s : 0.0;
    }
    return 1.0;
}

static void rocket_accel(const double *v, const double *wind, double k, double g, double *a)
{
    double r0 = v[0] - wind[0], r1 = v[1] - wind[1], r2 = v[2] - wind[2];
    if (k == 0.0) {
        a[0] = 0.0;
        a[1] = 0.0;
        a[2] = g;
        return;
    }
    double s = sqrt(r0 * r0 + r1 * r1 + r2 * r2);
    a[0] = -k * s * r0;
    a[1] = -k * s * r1;
    a[2] = g - k * s * r2;
}

/* physics/rocket.py py_coast (rocket_step in the steady wind at the rocket's height, step by step):
   rocket_coast(p: 3, v: 3, dt, n, mass, drag_area, rho, g, profile: 9) -> (p, v, in_flight, steps) */
static PyObject *rocket_coast(PyObject *self, PyObject *args)
{
    PyObject *po, *vo, *wo;
    double dt, mass, area, rho, g, p[3], v[3], prof[9];
    long n;
    if (!PyArg_ParseTuple(args, "OOdlddddO", &po, &vo, &dt, &n, &mass, &area, &rho, &g, &wo))
        return NULL;
    if (read_floats(po, p, 3, "p") || read_floats(vo, v, 3, "v") || read_floats(wo, prof, 9, "profile"))
        return NULL;
    int flying = 1;
    long steps = 0;
    double k = 0.5 * rho * area / mass;
    while (flying && steps < n) {
        double scale = profile_scale((int)prof[6], -p[2], prof[7], prof[8]);
        double wind[3] = {prof[0] + scale * prof[3], prof[1] + scale * prof[4], prof[2] + scale * prof[5]};
        double h = 0.5 * dt, u[3], k1v[3], k2v[3], k3v[3], k4v[3], k1p[3], k2p[3], k3p[3], k4p[3];
        for (int i = 0; i < 3; i++) k1p[i] = v[i];
        rocket_accel(v, wind, k, g, k1v);
        /* the stages' positions do not matter: the wind is held over the step */
        for (int i = 0; i < 3; i++) u[i] = v[i] + h * k1v[i];
        for (int i = 0; i < 3; i++) k2p[i] = u[i];
        rocket_accel(u, wind, k, g, k2v);
        for (int i = 0; i < 3; i++) u[i] = v[i] + h * k2v[i];
        for (int i = 0; i < 3; i++) k3p[i] = u[i];
        rocket_accel(u, wind, k, g, k3v);
        for (int i = 0; i < 3; i++) u[i] = v[i] + dt * k3v[i];
        for (int i = 0; i < 3; i++) k4p[i] = u[i];
        rocket_accel(u, wind, k, g, k4v);
        double s = dt / 6.0, p1[3], v1[3];
        for (int i = 0; i < 3; i++) {
            p1[i] = p[i] + s * (k1p[i] + 2 * k2p[i] + 2 * k3p[i] + k4p[i]);
            v1[i] = v[i] + s * (k1v[i] + 2 * k2v[i] + 2 * k3v[i] + k4v[i]);
        }
        steps++;
        if (!isfinite((p1[0] + p1[1] + p1[2]) + (v1[0] + v1[1] + v1[2]))) {
            flying = 0; /* lost: keep the last finite state */
            break;
        }
        if (p1[2] >= 0.0) {
            double frac = p1[2] != p[2] ? p[2] / (p[2] - p1[2]) : 1.0;
            for (int i = 0; i < 2; i++) p[i] = p[i] + frac * (p1[i] - p[i]);
            p[2] = 0.0;
            for (int i = 0; i < 3; i++) v[i] = v1[i];
            flying = 0;
            break;
        }
        for (int i = 0; i < 3; i++) {
            p[i] = p1[i];
            v[i] = v1[i];
        }
    }
    return Py_BuildValue("((ddd)(ddd)il)", p[0], p[1], p[2], v[0], v[1], v[2], flying, steps);
}

static PyMethodDef methods[] = {
    {"rk4_step", rk4_step, METH_VARARGS, "One physics step (see sitl.physics.kernel.rk4_step)."},
    {"rk4_steps", rk4_steps, METH_VARARGS, "Up to n physics steps (see sitl.physics.kernel.rk4_steps)."},
    {"rocket_coast", rocket_coast, METH_VARARGS, "The rocket's ballistic flight (see sitl.physics.rocket_ballistic.py_coast)."},
    {"specific_force", specific_force, METH_VARARGS,
     "What an accelerometer reads (see sitl.physics.kernel.specific_force)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_kernel",
                                    "The physics step kernel in C (sitl.physics.kernel is the reference).",
                                    -1, methods};

PyMODINIT_FUNC PyInit__kernel(void)
{
    return PyModule_Create(&module);
}
