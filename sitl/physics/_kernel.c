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

static PyMethodDef methods[] = {
    {"rk4_step", rk4_step, METH_VARARGS, "One physics step (see sitl.physics.kernel.rk4_step)."},
    {"rk4_steps", rk4_steps, METH_VARARGS, "Up to n physics steps (see sitl.physics.kernel.rk4_steps)."},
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
