/* The PyBullet world's measured state, assembled from PyBullet's result tuples, compiled.
 *
 * The same arithmetic as the Python form in wbj/sim/world.py (World._advance's joint read,
 * World._classify, World._foot_rows, World._read_state; pybullet.getMatrixFromQuaternion,
 * i.e. Bullet's btMatrix3x3::setRotation), operation for operation and in the same order, in
 * IEEE-754 double precision, compiled with -ffp-contract=off: bitwise the Python form's
 * (tests/test_native_world.py). Called through ctypes.PyDLL, with the interpreter's lock held:
 * the tuples are read with the stable C API (declared below, resolved against the running
 * interpreter), and a malformed tuple leaves a Python exception set, which ctypes raises.
 *
 * Every pointer comes from one table, `io` (WBJ_IO_* below), set up once per world; the
 * measured state is written into the block `s` (WBJ_S_*) and the feet's contact flags, the
 * world's constants read from `c` (WBJ_C_*) and the integer maps from `m` (WBJ_M_*). The enums
 * below are the layout; wbj/native/__init__.py reads it from them. Units: m, rad, m/s, rad/s,
 * N, N m.
 */
#include <stddef.h>

typedef struct _object PyObject;
typedef ptrdiff_t Py_ssize_t;
extern Py_ssize_t PyTuple_Size(PyObject *);
extern PyObject *PyTuple_GetItem(PyObject *, Py_ssize_t);
extern double PyFloat_AsDouble(PyObject *);
extern long PyLong_AsLong(PyObject *);
extern PyObject *PyErr_Occurred(void);

enum { WBJ_IO_S = 0, WBJ_IO_C = 1, WBJ_IO_M = 2, WBJ_IO_IN_CONTACT = 3 /* (4) bool */, WBJ_IO_SIZE = 4 };

enum {
    WBJ_S_X_B = 0,      /* (3) base position */
    WBJ_S_R_B = 3,      /* (9) world-from-body rotation, row-major */
    WBJ_S_V_B = 12,     /* (3) */
    WBJ_S_OMEGA_B = 15, /* (3) */
    WBJ_S_Q = 18,       /* (12) joint angles */
    WBJ_S_QD = 30,      /* (12) joint velocities */
    WBJ_S_TAU = 42,     /* (12) the motors' torques summed over the period's physics steps */
    WBJ_S_FEET = 54,    /* (12) foot centres, world, rows */
    WBJ_S_FORCE = 66,   /* (12) ground force on each foot, rows */
    WBJ_S_POINT = 78,   /* (12) contact points, rows (airborne: x, y of the foot, z 0) */
    WBJ_S_NON_FOOT = 90, /* 1.0 or 0.0 */
    WBJ_S_SIZE = 91,
};

enum {
    WBJ_C_FOOT_POINT = 0, /* (12) each foot centre in its link's frame, rows */
    WBJ_C_REACH2 = 12,    /* [m^2] (foot radius + tolerance)^2 */
    WBJ_C_SIZE = 13,
};

enum {
    WBJ_M_N_JOINTS = 0, /* 12 */
    WBJ_M_N_LINKS = 1,  /* n_links: the entries of the link map (link index + 1: base -1) */
    WBJ_M_N_GROUND = 2, /* n_ground: the ground's bodies */
    WBJ_M_LINK_LEG = 3, /* (n_links) the leg of a foot link, -1 for any other link; then */
                        /* (n_ground) the ground's body ids */
};

/* t[i] (borrowed); NULL with IndexError or SystemError set when t is no tuple that long */
static PyObject *item(PyObject *t, Py_ssize_t i) { return PyTuple_GetItem(t, i); }

/* float(t[i]); -1.0 with the exception set on an error (the caller checks PyErr_Occurred) */
static double real(PyObject *t, Py_ssize_t i)
{
    PyObject *o = PyTuple_GetItem(t, i);
    return o == NULL ? -1.0 : PyFloat_AsDouble(o);
}

/* int(t[i]); -1 with the exception set on an error */
static long integer(PyObject *t, Py_ssize_t i)
{
    PyObject *o = PyTuple_GetItem(t, i);
    return o == NULL ? -1 : PyLong_AsLong(o);
}

/* btMatrix3x3::setRotation of the quaternion (x, y, z, w), row-major */
static void quat_matrix(double x, double y, double z, double w, double *m)
{
    const double d = x * x + y * y + z * z + w * w;
    const double s = 2.0 / d;
    const double xs = x * s, ys = y * s, zs = z * s;
    const double wx = w * xs, wy = w * ys, wz = w * zs;
    const double xx = x * xs, xy = x * ys, xz = x * zs;
    const double yy = y * ys, yz = y * zs, zz = z * zs;
    m[0] = 1.0 - (yy + zz), m[1] = xy - wz, m[2] = xz + wy;
    m[3] = xy + wz, m[4] = 1.0 - (xx + zz), m[5] = yz - wx;
    m[6] = xz - wy, m[7] = yz + wx, m[8] = 1.0 - (xx + yy);
}

/* One physics step's getJointStates: q, qd, and the motor torque added to the period's sum
 * (first: the sum starts from 0.0, as numpy's zeros). Returns 0, or -1 with an exception. */
int wbj_pb_joints(PyObject *js, void *const *io, int first)
{
    double *s = io[WBJ_IO_S];
    const long long *m = io[WBJ_IO_M];
    const Py_ssize_t n = (Py_ssize_t)m[WBJ_M_N_JOINTS];
    for (Py_ssize_t j = 0; j < n; j++) {
        PyObject *row = item(js, j);
        if (row == NULL)
            return -1;
        s[WBJ_S_Q + j] = real(row, 0);
        s[WBJ_S_QD + j] = real(row, 1);
        const double motor = real(row, 3);
        s[WBJ_S_TAU + j] = (first ? 0.0 : s[WBJ_S_TAU + j]) + motor;
        if (PyErr_Occurred())
            return -1;
    }
    return PyErr_Occurred() ? -1 : 0;
}

/* The feet (getLinkStates of the foot links) and the contacts (getContactPoints of the robot
 * as body A): each foot's centre, its ground force and force-weighted contact point, whether
 * it is pressed, and whether any other link touches. Returns 0, or -1 with an exception. */
int wbj_pb_contacts(PyObject *contacts, PyObject *links, void *const *io)
{
    double *s = io[WBJ_IO_S];
    const double *c = io[WBJ_IO_C];
    const long long *m = io[WBJ_IO_M];
    unsigned char *in_contact = io[WBJ_IO_IN_CONTACT];
    double *feet = s + WBJ_S_FEET;
    for (int i = 0; i < 4; i++) {
        PyObject *link = item(links, i);
        if (link == NULL)
            return -1;
        PyObject *origin = item(link, 4), *quat = item(link, 5);
        if (origin == NULL || quat == NULL)
            return -1;
        double rot[9];
        quat_matrix(real(quat, 0), real(quat, 1), real(quat, 2), real(quat, 3), rot);
        const double fx = c[WBJ_C_FOOT_POINT + 3 * i], fy = c[WBJ_C_FOOT_POINT + 3 * i + 1],
                     fz = c[WBJ_C_FOOT_POINT + 3 * i + 2];
        const double ox = real(origin, 0), oy = real(origin, 1), oz = real(origin, 2);
        feet[3 * i] = ox + rot[0] * fx + rot[1] * fy + rot[2] * fz;
        feet[3 * i + 1] = oy + rot[3] * fx + rot[4] * fy + rot[5] * fz;
        feet[3 * i + 2] = oz + rot[6] * fx + rot[7] * fy + rot[8] * fz;
    }
    if (PyErr_Occurred())
        return -1;
    const long long n_links = m[WBJ_M_N_LINKS], n_ground = m[WBJ_M_N_GROUND];
    const long long *link_leg = m + WBJ_M_LINK_LEG, *ground = link_leg + n_links;
    const double reach2 = c[WBJ_C_REACH2];
    double f[4][3] = {{0.0}}, p[4][3] = {{0.0}}, total[4] = {0.0, 0.0, 0.0, 0.0};
    int any[4] = {0, 0, 0, 0};
    int non_foot = 0;
    const Py_ssize_t n = PyTuple_Size(contacts);
    if (n < 0)
        return -1;
    for (Py_ssize_t k = 0; k < n; k++) {
        PyObject *ct = item(contacts, k);
        if (ct == NULL)
            return -1;
        const long link = integer(ct, 3);
        int leg = (link + 1 >= 0 && link + 1 < n_links) ? (int)link_leg[link + 1] : -1;
        if (leg >= 0) {
            const long body = integer(ct, 2);
            int on_ground = 0;
            for (long long g = 0; g < n_ground; g++)
                if (ground[g] == body)
                    on_ground = 1;
            if (on_ground) {
                PyObject *pa = item(ct, 5);
                if (pa == NULL)
                    return -1;
                const double dx = real(pa, 0) - feet[3 * leg], dy = real(pa, 1) - feet[3 * leg + 1],
                             dz = real(pa, 2) - feet[3 * leg + 2];
                if (!(dx * dx + dy * dy + dz * dz <= reach2))
                    leg = -1;
            } else {
                leg = -1;
            }
        }
        if (PyErr_Occurred())
            return -1;
        if (leg < 0) { /* body, upper leg, shin, or the robot on itself */
            if (!non_foot && (real(ct, 8) <= 0.0 || real(ct, 9) > 0.0))
                non_foot = 1;
            continue;
        }
        PyObject *nrm = item(ct, 7), *d1 = item(ct, 11), *d2 = item(ct, 13);
        if (nrm == NULL || d1 == NULL || d2 == NULL)
            return -1;
        const double fn = real(ct, 9), t1 = real(ct, 10), t2 = real(ct, 12);
        f[leg][0] += fn * real(nrm, 0) + t1 * real(d1, 0) + t2 * real(d2, 0);
        f[leg][1] += fn * real(nrm, 1) + t1 * real(d1, 1) + t2 * real(d2, 1);
        f[leg][2] += fn * real(nrm, 2) + t1 * real(d1, 2) + t2 * real(d2, 2);
        if (fn > 0.0) {
            PyObject *pt = item(ct, 6);
            if (pt == NULL)
                return -1;
            p[leg][0] += fn * real(pt, 0);
            p[leg][1] += fn * real(pt, 1);
            p[leg][2] += fn * real(pt, 2);
            total[leg] += fn;
        }
        any[leg] = 1;
    }
    if (PyErr_Occurred())
        return -1;
    for (int leg = 0; leg < 4; leg++) {
        double *force = s + WBJ_S_FORCE + 3 * leg, *point = s + WBJ_S_POINT + 3 * leg;
        force[0] = any[leg] ? f[leg][0] : 0.0;
        force[1] = any[leg] ? f[leg][1] : 0.0;
        force[2] = any[leg] ? f[leg][2] : 0.0;
        if (total[leg] > 0.0) {
            point[0] = p[leg][0] / total[leg];
            point[1] = p[leg][1] / total[leg];
            point[2] = p[leg][2] / total[leg];
        } else { /* airborne: the foot centre over the ground (z: the caller's ground) */
            point[0] = feet[3 * leg];
            point[1] = feet[3 * leg + 1];
            point[2] = 0.0;
        }
        in_contact[leg] = total[leg] > 0.0;
    }
    s[WBJ_S_NON_FOOT] = non_foot ? 1.0 : 0.0;
    return 0;
}

/* The base's pose and velocity (getBasePositionAndOrientation, getBaseVelocity). */
int wbj_pb_base(PyObject *pos, PyObject *quat, PyObject *lin, PyObject *ang, void *const *io)
{
    double *s = io[WBJ_IO_S];
    for (int i = 0; i < 3; i++) {
        s[WBJ_S_X_B + i] = real(pos, i);
        s[WBJ_S_V_B + i] = real(lin, i);
        s[WBJ_S_OMEGA_B + i] = real(ang, i);
    }
    quat_matrix(real(quat, 0), real(quat, 1), real(quat, 2), real(quat, 3), s + WBJ_S_R_B);
    return PyErr_Occurred() ? -1 : 0;
}
