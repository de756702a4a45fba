/*
 * What the C twins share: reading a Python sequence of numbers into a C array.
 * Included by sitl/physics/_kernel.c, sitl/autopilot/_estimator.c and
 * sitl/autopilot/control/_cascade.c (pyproject.toml puts sitl/ on their include path).
 */
#ifndef SITL_READ_FLOATS_H
#define SITL_READ_FLOATS_H

#define PY_SSIZE_T_CLEAN
#include <Python.h>

/* n numbers from seq into out; -1 with a Python exception set (named by what) if seq is not
   a sequence of exactly n numbers. */
static int read_floats(PyObject *seq, double *out, Py_ssize_t n, const char *what)
{
    PyObject *fast = PySequence_Fast(seq, what);
    if (fast == NULL)
        return -1;
    if (PySequence_Fast_GET_SIZE(fast) != n) {
        PyErr_Format(PyExc_ValueError, "%s: expected %zd values, got %zd", what, n,
                     PySequence_Fast_GET_SIZE(fast));
        Py_DECREF(fast);
        return -1;
    }
    PyObject **items = PySequence_Fast_ITEMS(fast);
    for (Py_ssize_t i = 0; i < n; i++) {
        out[i] = PyFloat_AsDouble(items[i]);
        if (out[i] == -1.0 && PyErr_Occurred()) {
            Py_DECREF(fast);
            return -1;
        }
    }
    Py_DECREF(fast);
    return 0;
}

#endif
