/*
 * The estimator's 400 Hz prediction in C: a line-for-line translation of
 * sitl/autopilot/estimator_kernel.py (the reference and the documentation, with the
 * layouts of x, imu and k).  tests/unit/test_estimator_engines.py checks both agree.
 *
 * predict(x: 14 floats, imu: 9, k: 9, dt: float) -> 20-tuple
 *
 * Built as an optional extension (pyproject.toml): without a C compiler the package
 * still installs and runs the interpreted prediction.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>

#include "_read_floats.h"
#include "autopilot/_estimator_core.h"

static PyObject *predict(PyObject *self, PyObject *args)
{
    PyObject *xo, *imuo, *ko;
    double dt, x[14], imu[9], k[9];
    if (!PyArg_ParseTuple(args, "OOOd", &xo, &imuo, &ko, &dt))
        return NULL;
    if (read_floats(xo, x, 14, "x") || read_floats(imuo, imu, 9, "imu") || read_floats(ko, k, 9, "k"))
        return NULL;
    double out[20];
    estimator_predict(x, imu, k, dt, out);
    PyObject *res = PyTuple_New(20);
    if (res == NULL)
        return NULL;
    for (int i = 0; i < 20; i++) PyTuple_SET_ITEM(res, i, PyFloat_FromDouble(out[i]));
    return res;
}

static PyMethodDef methods[] = {
    {"predict", predict, METH_VARARGS, "One prediction (see sitl.autopilot.estimator_kernel.predict)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_estimator", NULL, -1, methods};

PyMODINIT_FUNC PyInit__estimator(void)
{
    return PyModule_Create(&module);
}
