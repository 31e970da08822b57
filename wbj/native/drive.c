/* The servo drive's command of one control period (wbj.simulation.Drive.step), compiled.
 *
 * The same arithmetic as the Python form in wbj/simulation.py (Drive.step, _reanchored,
 * _kabsch_rotation), operation for operation and in the same order, in IEEE-754 double
 * precision: compiled with -ffp-contract=off (no fused multiply-add) and -fno-builtin (sin and
 * cos stay the libm calls Python's math module makes, never fused into sincos), the results
 * are bitwise the Python form's (tests/test_native_drive.py checks that on seeded inputs and on
 * whole runs). The enums below are the blocks' layout; wbj/native/__init__.py reads it from them.
 *
 * Every pointer comes from one table, `io` (WBJ_IO_* below), set up once per drive; the
 * doubles of one period live in the drive's block `d` (WBJ_D_*), its integers in `n`
 * (WBJ_N_*). Units: rad, rad/s, s, m, N.
 */
#include <math.h>
#include <string.h>

enum {
    WBJ_IO_D = 0,      /* the drive's double block */
    WBJ_IO_N = 1,      /* the drive's int64 block */
    WBJ_IO_Q_CMD = 2,  /* (12) the servo command, Drive.q_cmd: read, then written */
    WBJ_IO_QD = 3,     /* (12) the tick's joint velocity [rad/s] */
    WBJ_IO_KIN_Q = 4,  /* (12) the kinematics function's input */
    WBJ_IO_KIN_FEET = 5, /* (12) its feet, body frame, rows of (4, 3) */
    WBJ_IO_KIN_JAC = 6,  /* (36) its leg Jacobians, column-major, leg after leg */
    WBJ_IO_SIZE = 7,
};

enum {
    WBJ_D_Q_A = 0,       /* (12) measured joint angles */
    WBJ_D_MAX_ERROR = 12,  /* (12) the anti-windup window */
    WBJ_D_LOWER = 24,    /* (12) joint limits */
    WBJ_D_UPPER = 36,    /* (12) */
    WBJ_D_X_B = 48,      /* (3) measured body position */
    WBJ_D_R_B = 51,      /* (9) measured world-from-body rotation, row-major */
    WBJ_D_FEET = 60,     /* (12) measured feet, world, rows */
    WBJ_D_FZ = 72,       /* (4) each foot's vertical contact force */
    WBJ_D_ANCHORS = 76,  /* (12) the stance feet's anchors, world, rows (kept between periods) */
    WBJ_D_ROTATION = 88,      /* (9) the last fit's rotation, row-major (kept between periods) */
    WBJ_D_Q_NEXT = 97,   /* (12) the command before the limits' clip */
    WBJ_D_DT = 109,      /* the control period [s] */
    WBJ_D_ANCHOR_FORCE = 110, /* [N] */
    WBJ_D_SIZE = 111,
};

enum {
    WBJ_N_ANTI_WINDUP = 0,
    WBJ_N_REANCHOR = 1,
    WBJ_N_LATCH = 2,    /* 1: a new stance, the anchors latch to the measured feet */
    WBJ_N_HAS_ROTATION = 3,  /* 1: WBJ_D_ROTATION holds the last fit's rotation */
    WBJ_N_K = 4,        /* the number of stance legs */
    WBJ_N_STANCE = 5,   /* (4) their indices */
    WBJ_N_SIZE = 9,
};

#define KABSCH_MAX_STEPS 8
#define KABSCH_STEP_TOL 1e-5
#define SMALL_ANGLE 1e-4

/* np.maximum and np.minimum on finite values */
static double max2(double a, double b) { return a >= b ? a : b; }
static double min2(double a, double b) { return a <= b ? a : b; }

/* q_cmd = min(max(q_next, lower), upper) */
static void clip_limits(const double *d, double *q_cmd)
{
    for (int i = 0; i < 12; i++)
        q_cmd[i] = min2(max2(d[WBJ_D_Q_NEXT + i], d[WBJ_D_LOWER + i]), d[WBJ_D_UPPER + i]);
}

/* The first half of Drive.step: q_next = q_cmd + qd dt, clipped to the window about q_a.
 * Without re-anchoring the limits' clip writes q_cmd and 0 is returned. With it, q_next goes
 * to the kinematics function's input, the anchors are latched or follow the loaded feet, and
 * 1 is returned: evaluate the kinematics, then call wbj_drive_reanchor. */
int wbj_drive_command(void *const *io)
{
    double *d = io[WBJ_IO_D];
    long long *n = io[WBJ_IO_N];
    double *q_cmd = io[WBJ_IO_Q_CMD];
    const double *qd = io[WBJ_IO_QD];
    const double dt = d[WBJ_D_DT];
    double *q_next = d + WBJ_D_Q_NEXT;
    for (int i = 0; i < 12; i++)
        q_next[i] = q_cmd[i] + qd[i] * dt;
    if (n[WBJ_N_ANTI_WINDUP]) {
        for (int i = 0; i < 12; i++)
            q_next[i] = max2(q_next[i], d[WBJ_D_Q_A + i] - d[WBJ_D_MAX_ERROR + i]);
        for (int i = 0; i < 12; i++)
            q_next[i] = min2(q_next[i], d[WBJ_D_Q_A + i] + d[WBJ_D_MAX_ERROR + i]);
    }
    if (!n[WBJ_N_REANCHOR]) {
        clip_limits(d, q_cmd);
        return 0;
    }
    memcpy(io[WBJ_IO_KIN_Q], q_next, 12 * sizeof(double));
    if (n[WBJ_N_LATCH]) {
        memcpy(d + WBJ_D_ANCHORS, d + WBJ_D_FEET, 12 * sizeof(double));
        n[WBJ_N_HAS_ROTATION] = 0;
        n[WBJ_N_LATCH] = 0;
    }
    for (int i = 0; i < 4; i++)
        if (d[WBJ_D_FZ + i] >= d[WBJ_D_ANCHOR_FORCE])
            memcpy(d + WBJ_D_ANCHORS + 3 * i, d + WBJ_D_FEET + 3 * i, 3 * sizeof(double));
    return 1;
}

/* B = R H, both row-major */
static void times(const double *r, const double *h, double *b)
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            b[3 * i + j] = r[3 * i] * h[j] + r[3 * i + 1] * h[3 + j] + r[3 * i + 2] * h[6 + j];
}

/* _kabsch_rotation: Newton's method on SO(3) from `start` (NULL: the identity). Returns 1
 * with the rotation in `out`, or 0 when the maximum is not certified (use the SVD form). */
static int kabsch_rotation(const double *h, const double *start, double *out)
{
    double r[9], b[9];
    if (start == NULL) {
        static const double eye[9] = {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
        memcpy(r, eye, sizeof r);
        memcpy(b, h, sizeof b);
    } else {
        memcpy(r, start, sizeof r);
        times(r, h, b);
    }
    for (int step = 0; step < KABSCH_MAX_STEPS; step++) {
        const double b00 = b[0], b01 = b[1], b02 = b[2], b10 = b[3], b11 = b[4], b12 = b[5],
                     b20 = b[6], b21 = b[7], b22 = b[8];
        const double g0 = b12 - b21, g1 = b20 - b02, g2 = b01 - b10;
        const double tr = b00 + b11 + b22;
        const double k00 = tr - b00, k11 = tr - b11, k22 = tr - b22;
        const double k01 = -0.5 * (b01 + b10), k02 = -0.5 * (b02 + b20),
                     k12 = -0.5 * (b12 + b21);
        const double c00 = k11 * k22 - k12 * k12;
        const double c01 = k02 * k12 - k01 * k22;
        const double c02 = k01 * k12 - k02 * k11;
        const double det = k00 * c00 + k01 * c01 + k02 * c02;
        if (!(k00 > 0.0 && k00 * k11 - k01 * k01 > 0.0 && det > 0.0))
            return 0;
        const double c11 = k00 * k22 - k02 * k02;
        const double c12 = k01 * k02 - k00 * k12;
        const double c22 = k00 * k11 - k01 * k01;
        const double w0 = (c00 * g0 + c01 * g1 + c02 * g2) / det;
        const double w1 = (c01 * g0 + c11 * g1 + c12 * g2) / det;
        const double w2 = (c02 * g0 + c12 * g1 + c22 * g2) / det;
        const double theta2 = w0 * w0 + w1 * w1 + w2 * w2;
        double a, bb;
        if (theta2 < SMALL_ANGLE * SMALL_ANGLE) {
            a = 1.0 - theta2 / 6.0;
            bb = 0.5 - theta2 / 24.0;
        } else {
            const double theta = sqrt(theta2);
            a = sin(theta) / theta;
            bb = (1.0 - cos(theta)) / theta2;
        }
        const double e00 = 1.0 + bb * (w0 * w0 - theta2), e11 = 1.0 + bb * (w1 * w1 - theta2),
                     e22 = 1.0 + bb * (w2 * w2 - theta2);
        const double bw01 = bb * w0 * w1, bw02 = bb * w0 * w2, bw12 = bb * w1 * w2;
        const double e01 = bw01 - a * w2, e10 = bw01 + a * w2;
        const double e02 = bw02 + a * w1, e20 = bw02 - a * w1;
        const double e12 = bw12 - a * w0, e21 = bw12 + a * w0;
        const double e[9] = {e00, e01, e02, e10, e11, e12, e20, e21, e22};
        double next[9];
        times(e, r, next);
        memcpy(r, next, sizeof r);
        if (theta2 < KABSCH_STEP_TOL * KABSCH_STEP_TOL) {
            memcpy(out, r, sizeof r);
            return 1;
        }
        times(r, h, b);
    }
    return 0;
}

/* The second half of Drive.step with re-anchoring (_reanchored, then the limits' clip), on
 * the kinematics function's outputs at q_next. Returns 0 with q_cmd written, the fit's
 * rotation kept; 1 when the rotation search is not certified (the Python form's SVD is
 * needed) and 2 when a stance leg's Jacobian is singular, both with q_cmd untouched. */
int wbj_drive_reanchor(void *const *io)
{
    double *d = io[WBJ_IO_D];
    long long *n = io[WBJ_IO_N];
    const double *feet = io[WBJ_IO_KIN_FEET];
    const double *jac = io[WBJ_IO_KIN_JAC];
    const double *R = d + WBJ_D_R_B;
    const double R00 = R[0], R01 = R[1], R02 = R[2], R10 = R[3], R11 = R[4], R12 = R[5],
                 R20 = R[6], R21 = R[7], R22 = R[8];
    const double x0 = d[WBJ_D_X_B], x1 = d[WBJ_D_X_B + 1], x2 = d[WBJ_D_X_B + 2];
    const int k = (int)n[WBJ_N_K];
    double src[4][3], tgt[4][3];
    double cs0 = 0.0, cs1 = 0.0, cs2 = 0.0, ct0 = 0.0, ct1 = 0.0, ct2 = 0.0;
    for (int s = 0; s < k; s++) {
        const int i = (int)n[WBJ_N_STANCE + s];
        const double *anchor = d + WBJ_D_ANCHORS + 3 * i;
        const double p0 = anchor[0] - x0, p1 = anchor[1] - x1, p2 = anchor[2] - x2;
        const double a0 = R00 * p0 + R10 * p1 + R20 * p2;
        const double a1 = R01 * p0 + R11 * p1 + R21 * p2;
        const double a2 = R02 * p0 + R12 * p1 + R22 * p2;
        const double f0 = feet[3 * i], f1 = feet[3 * i + 1], f2 = feet[3 * i + 2];
        src[s][0] = a0, src[s][1] = a1, src[s][2] = a2;
        tgt[s][0] = f0, tgt[s][1] = f1, tgt[s][2] = f2;
        cs0 = cs0 + a0, cs1 = cs1 + a1, cs2 = cs2 + a2;
        ct0 = ct0 + f0, ct1 = ct1 + f1, ct2 = ct2 + f2;
    }
    const double kd = (double)k;
    cs0 = cs0 / kd, cs1 = cs1 / kd, cs2 = cs2 / kd;
    ct0 = ct0 / kd, ct1 = ct1 / kd, ct2 = ct2 / kd;
    double h[9] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    for (int s = 0; s < k; s++) {
        const double a0 = src[s][0] - cs0, a1 = src[s][1] - cs1, a2 = src[s][2] - cs2;
        const double f0 = tgt[s][0] - ct0, f1 = tgt[s][1] - ct1, f2 = tgt[s][2] - ct2;
        src[s][0] = a0, src[s][1] = a1, src[s][2] = a2;
        tgt[s][0] = f0, tgt[s][1] = f1, tgt[s][2] = f2;
        h[0] = h[0] + a0 * f0, h[1] = h[1] + a0 * f1, h[2] = h[2] + a0 * f2;
        h[3] = h[3] + a1 * f0, h[4] = h[4] + a1 * f1, h[5] = h[5] + a1 * f2;
        h[6] = h[6] + a2 * f0, h[7] = h[7] + a2 * f1, h[8] = h[8] + a2 * f2;
    }
    double q[9];
    if (!kabsch_rotation(h, n[WBJ_N_HAS_ROTATION] ? d + WBJ_D_ROTATION : NULL, q))
        return 1;
    const double P00 = R00 * R00 + R10 * R10, P11 = R01 * R01 + R11 * R11,
                 P22 = R02 * R02 + R12 * R12;
    const double P01 = R00 * R01 + R10 * R11, P02 = R00 * R02 + R10 * R12,
                 P12 = R01 * R02 + R11 * R12;
    double out[12];
    memcpy(out, d + WBJ_D_Q_NEXT, sizeof out);
    for (int s = 0; s < k; s++) {
        const int i = (int)n[WBJ_N_STANCE + s];
        const double a0 = src[s][0], a1 = src[s][1], a2 = src[s][2];
        const double d0 = tgt[s][0] - (q[0] * a0 + q[1] * a1 + q[2] * a2);
        const double d1 = tgt[s][1] - (q[3] * a0 + q[4] * a1 + q[5] * a2);
        const double d2 = tgt[s][2] - (q[6] * a0 + q[7] * a1 + q[8] * a2);
        const double r0 = P00 * d0 + P01 * d1 + P02 * d2;
        const double r1 = P01 * d0 + P11 * d1 + P12 * d2;
        const double r2 = P02 * d0 + P12 * d1 + P22 * d2;
        const double *J = jac + 9 * i; /* J[a][b] = J[3 b + a] */
        const double j00 = J[0], j10 = J[1], j20 = J[2], j01 = J[3], j11 = J[4], j21 = J[5],
                     j02 = J[6], j12 = J[7], j22 = J[8];
        const double c00 = j11 * j22 - j12 * j21, c01 = j02 * j21 - j01 * j22,
                     c02 = j01 * j12 - j02 * j11;
        const double c10 = j12 * j20 - j10 * j22, c11 = j00 * j22 - j02 * j20,
                     c12 = j02 * j10 - j00 * j12;
        const double c20 = j10 * j21 - j11 * j20, c21 = j01 * j20 - j00 * j21,
                     c22 = j00 * j11 - j01 * j10;
        const double det = j00 * c00 + j01 * c10 + j02 * c20;
        if (det == 0.0)
            return 2;
        out[3 * i] = out[3 * i] - (c00 * r0 + c01 * r1 + c02 * r2) / det;
        out[3 * i + 1] = out[3 * i + 1] - (c10 * r0 + c11 * r1 + c12 * r2) / det;
        out[3 * i + 2] = out[3 * i + 2] - (c20 * r0 + c21 * r1 + c22 * r2) / det;
    }
    memcpy(d + WBJ_D_Q_NEXT, out, sizeof out);
    memcpy(d + WBJ_D_ROTATION, q, sizeof q);
    n[WBJ_N_HAS_ROTATION] = 1;
    clip_limits(d, io[WBJ_IO_Q_CMD]);
    return 0;
}
