/*
 * The control cascade's tick in C: a translation of sitl/autopilot/control/ (position.py's
 * velocity target and velocity PIDs, attitude.py's attitude_from_accel, collective_thrust,
 * rate_target, torque and mix, pid.py's PID, cascade.py's ControlCascade.update).  The Python
 * modules are the reference and the documentation; this file only makes the 400 Hz tick fast.
 * tests/unit/test_control_engines.py flies both side by side and checks they agree.
 *
 * step(target: 16, state: 13, gains: 42, pid: 24, model: 28, dt, frozen, spin_min) -> 34-tuple
 * (the layouts are those of sitl/autopilot/control/compiled_cascade.py).
 *
 * Built as an optional extension (pyproject.toml): without a C compiler the package installs
 * and runs the Python cascade.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>

#include "_read_floats.h"
#include "autopilot/control/_cascade_core.h"

static PyObject *step(PyObject *self, PyObject *args)
{
    PyObject *to, *so, *go, *po, *mo;
    double dt, spin_min;
    int frozen;
    double t[N_TARGET], x[N_STATE], g[N_GAINS], pid[N_PID], m[N_MODEL];
    if (!PyArg_ParseTuple(args, "OOOOOdpd", &to, &so, &go, &po, &mo, &dt, &frozen, &spin_min))
        return NULL;
    if (read_floats(to, t, N_TARGET, "target") || read_floats(so, x, N_STATE, "state")
        || read_floats(go, g, N_GAINS, "gains") || read_floats(po, pid, N_PID, "pid")
        || read_floats(mo, m, N_MODEL, "model"))
        return NULL;
    double thr[4], q_des[4], collective;
    int saturated = cascade_step(t, x, g, pid, m, dt, frozen, spin_min, thr, &collective, q_des);
    PyObject *out = PyTuple_New(10 + N_PID);
    if (out == NULL)
        return NULL;
    for (int i = 0; i < 4; i++)
        PyTuple_SET_ITEM(out, i, PyFloat_FromDouble(thr[i]));
    PyTuple_SET_ITEM(out, 4, PyBool_FromLong(saturated));
    PyTuple_SET_ITEM(out, 5, PyFloat_FromDouble(collective));
    for (int i = 0; i < 4; i++)
        PyTuple_SET_ITEM(out, 6 + i, PyFloat_FromDouble(q_des[i]));
    for (int i = 0; i < N_PID; i++)
        PyTuple_SET_ITEM(out, 10 + i, PyFloat_FromDouble(pid[i]));
    return out;
}

static PyMethodDef methods[] = {
    {"step", step, METH_VARARGS, "One control tick (see sitl.autopilot.control.compiled_cascade)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_cascade",
                                    "The control cascade's tick in C (sitl.autopilot.control is the reference).",
                                    -1, methods};

PyMODINIT_FUNC PyInit__cascade(void)
{
    PyObject *m = PyModule_Create(&module);
    if (m == NULL)
        return NULL;
    /* The gains' layout by name (CASCADE_GAINS in _cascade_core.h): Python packs by it. */
    static const char *names[] = {
#define X(name) #name,
        CASCADE_GAINS(X)
#undef X
    };
    PyObject *t = PyTuple_New(N_GAINS);
    if (t == NULL) {
        Py_DECREF(m);
        return NULL;
    }
    for (Py_ssize_t i = 0; i < N_GAINS; i++) {
        PyObject *s = PyUnicode_FromString(names[i]);
        if (s == NULL) {
            Py_DECREF(t);
            Py_DECREF(m);
            return NULL;
        }
        PyTuple_SET_ITEM(t, i, s);
    }
    if (PyModule_AddObject(m, "GAIN_NAMES", t) < 0) {
        Py_DECREF(t);
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
