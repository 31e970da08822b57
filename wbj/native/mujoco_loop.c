/* The case phase's control loop on the MuJoCo world, compiled: whole periods with no Python.
 *
 * One period k of wbj.simulation.case_phase, as its Python loop does it with the compiled state
 * read and drive (wbj/native/mujoco_state.c, drive.c, called here through their pointers):
 *   1. the measured state (wbj_mj_state);
 *   2. the references of sample k (the tracked point's row, the other task's hold);
 *   3. the controller's tick: its generated function, the same compiled code CasADi calls;
 *   4. the drive's command (wbj_drive_command, the kinematics' generated function,
 *      wbj_drive_reanchor);
 *   5. the log's row k and the fall test (wbj.simulation.RunLog.put, is_fallen);
 *   6. MujocoWorld._advance: the position servo's constraint targets, each physics step with the
 *      torque limit's active set (_physics_step: a state save, the step, a retaken step for each
 *      new saturated joint), the period's mean torque, the kinematics at the new pose.
 * The same operations in the same order, in IEEE-754 double precision, compiled with
 * -ffp-contract=off: a run is bitwise the Python loop's (tests/test_compiled_loop.py).
 *
 * What the loop leaves to Python, by its return code (the Python loop then does that period):
 *   TICK_NOT_FINITE     the tick's output is not finite (the Python tick raises its error);
 *   REANCHOR_PYTHON     the fit needs the SVD, or a leg is singular (Drive._reanchor_python),
 *                       then wbj_mj_finish(io) ends the period;
 *   COMMAND_NOT_FINITE  a non-finite servo command (World.step raises its error);
 *   FALLEN              period N_NEXT - 1 fell (is_fallen), with report_fall set.
 *
 * Every pointer comes from one table, `io` (WBJ_IO_* below); the loop's doubles live in `D`
 * (WBJ_D_*), its integers in `N` (WBJ_N_*). The other libraries' block offsets are given in N
 * (wbj/native/__init__.py reads each file's enums, the one place each layout is written).
 * Units: rad, rad/s, s, m, N, N m.
 */
#include <math.h>
#include <mujoco/mujoco.h>

enum {
    WBJ_IO_MODEL = 0,
    WBJ_IO_DATA = 1,
    WBJ_IO_D = 2,            /* the loop's double block */
    WBJ_IO_N = 3,            /* the loop's int64 block */
    WBJ_IO_SAVED = 4,        /* (mj_stateSize) the state a retaken step restarts from */
    WBJ_IO_MJ_STEP = 5,      /* MuJoCo's functions */
    WBJ_IO_MJ_KINEMATICS = 6,
    WBJ_IO_MJ_COM_POS = 7,
    WBJ_IO_MJ_GET_STATE = 8,
    WBJ_IO_MJ_SET_STATE = 9,
    WBJ_IO_STATE = 10,       /* wbj_mj_state, its pointer table, its state block */
    WBJ_IO_STATE_IO = 11,
    WBJ_IO_STATE_S = 12,
    WBJ_IO_COMMAND = 13,     /* wbj_drive_command, wbj_drive_reanchor, the drive's table, */
    WBJ_IO_REANCHOR = 14,    /* its double block, its joint velocity input (12), */
    WBJ_IO_DRIVE_IO = 15,    /* the servo command it writes (12) */
    WBJ_IO_DRIVE_D = 16,
    WBJ_IO_DRIVE_QD = 17,
    WBJ_IO_Q_CMD = 18,
    WBJ_IO_KIN = 19,         /* the kinematics' generated function and its arguments */
    WBJ_IO_KIN_ARG = 20,
    WBJ_IO_KIN_RES = 21,
    WBJ_IO_KIN_IW = 22,
    WBJ_IO_KIN_W = 23,
    WBJ_IO_TICK = 24,        /* the tick's generated function and its arguments: inputs */
    WBJ_IO_TICK_ARG = 25,    /* x_b, R_b (column-major), q_a, com_ref, swing_ref, ...; */
    WBJ_IO_TICK_RES = 26,    /* outputs qd_a (12), com_world (3), swing_world (3), checksum */
    WBJ_IO_TICK_IW = 27,
    WBJ_IO_TICK_W = 28,
    WBJ_IO_ROWS = 29,        /* (n, 6) the tracked point's references, one row per sample */
    WBJ_IO_HOLD = 30,        /* (6) the other task's held reference */
    WBJ_IO_LOG_ACTUAL = 31,  /* RunLog's arrays, row k written at period k */
    WBJ_IO_LOG_COM = 32,
    WBJ_IO_LOG_Q_A = 33,
    WBJ_IO_LOG_Q_CMD = 34,
    WBJ_IO_LOG_QD_CMD = 35,
    WBJ_IO_LOG_TAU = 36,
    WBJ_IO_LOG_X_B = 37,
    WBJ_IO_LOG_BODY_HEIGHT = 38,
    WBJ_IO_LOG_R_B = 39,
    WBJ_IO_LOG_CONTACT_FORCE = 40,
    WBJ_IO_LOG_CONTACT_POINT = 41,
    WBJ_IO_LOG_NON_FOOT = 42, /* bool */
    WBJ_IO_SIZE = 43,
};

enum {
    WBJ_D_BANDWIDTH = 0,      /* [rad/s] the position servo's bandwidth */
    WBJ_D_COS_MAX_TILT = 1,   /* cos of the fall test's tilt */
    WBJ_D_MIN_HEIGHT = 2,     /* [m] the fall test's body height */
    WBJ_D_TAU_MAX = 3,        /* (12) [N m] the servos' torque limits */
    WBJ_D_TAU = 15,           /* (12) [N m] the world's torque: the last period's mean */
    WBJ_D_SIZE = 27,
};

enum {
    WBJ_N_N_SUB = 0,          /* physics steps per period */
    WBJ_N_SERVO_RESET = 1,    /* 1: ctrl and eq_active to be set (MujocoWorld._servo_reset) */
    WBJ_N_TRACKED_COM = 2,    /* 1: the rows are the COM's, 0: the swing foot's */
    WBJ_N_STEP_COUNT = 3,     /* the world's periods since its reset */
    WBJ_N_NEXT = 4,           /* the next period to run (the first not done) */
    WBJ_N_REANCHOR = 5,       /* the drive re-anchors (Drive.reanchor) */
    WBJ_N_FORCE_HANDOFF = 6,  /* a period at which to hand the re-anchoring to Python (tests) */
    WBJ_N_EQ = 7,             /* (12) the servo equalities' ids, joint order */
    WBJ_N_ACT = 19,           /* (12) the motors' actuator ids */
    WBJ_N_EQ_TO_JOINT = 31,   /* (12) the joint of each equality id */
    WBJ_N_S_X_B = 43,         /* offsets into wbj_mj_state's block (mujoco_state.c's WBJ_S_*) */
    WBJ_N_S_R_B = 44,
    WBJ_N_S_FEET = 45,
    WBJ_N_S_FORCE = 46,
    WBJ_N_S_POINT = 47,
    WBJ_N_S_Q = 48,
    WBJ_N_S_NON_FOOT = 49,
    WBJ_N_DR_Q_A = 50,        /* offsets into the drive's block (drive.c's WBJ_D_*) */
    WBJ_N_DR_X_B = 51,
    WBJ_N_DR_R_B = 52,
    WBJ_N_DR_FEET = 53,
    WBJ_N_DR_FZ = 54,
    WBJ_N_SIZE = 55,
};

enum {
    WBJ_CODE_DONE = 0,
    WBJ_CODE_FALLEN = 1,
    WBJ_CODE_TICK_NOT_FINITE = 2,
    WBJ_CODE_REANCHOR_PYTHON = 3,
    WBJ_CODE_COMMAND_NOT_FINITE = 4,
};

typedef int (*casadi_function)(const double **arg, double **res, long long *iw, double *w,
                               int mem);
typedef int (*io_function)(void *const *io);
typedef int (*state_function)(void *const *io, int valid);

/* The torque (12) each servo constraint applied in the step just taken
 * (MujocoWorld._servo_torque): the equality rows come first, one per servo on, and the torque
 * of the row q - p is +force; a servo off applies none. */
static void servo_torque(const mjData *d, const long long *to_joint, double *tau)
{
    for (int j = 0; j < 12; j++)
        tau[j] = 0.0;
    for (int r = 0; r < d->ne; r++)
        tau[to_joint[d->efc_id[r]]] = d->efc_force[r];
}

/* One physics step of the stiff servo toward `target` (MujocoWorld._physics_step); the servo
 * torques into tau (12). */
static void physics_step(void *const *io, const double *target, double *tau)
{
    const mjModel *m = io[WBJ_IO_MODEL];
    mjData *d = io[WBJ_IO_DATA];
    const double *D = io[WBJ_IO_D];
    long long *N = io[WBJ_IO_N];
    mjtNum *saved = io[WBJ_IO_SAVED];
    void (*step)(const mjModel *, mjData *) = io[WBJ_IO_MJ_STEP];
    void (*get_state)(const mjModel *, const mjData *, mjtNum *, int) = io[WBJ_IO_MJ_GET_STATE];
    void (*set_state)(const mjModel *, mjData *, const mjtNum *, int) = io[WBJ_IO_MJ_SET_STATE];
    const long long *eq = N + WBJ_N_EQ, *act = N + WBJ_N_ACT, *to_joint = N + WBJ_N_EQ_TO_JOINT;
    const double *tau_max = D + WBJ_D_TAU_MAX;
    for (int j = 0; j < 12; j++)
        m->eq_data[mjNEQDATA * eq[j]] = target[j];
    if (N[WBJ_N_SERVO_RESET]) { /* every servo on, no motor torque */
        for (int j = 0; j < 12; j++) {
            d->ctrl[act[j]] = 0.0;
            d->eq_active[eq[j]] = 1;
        }
        N[WBJ_N_SERVO_RESET] = 0;
    }
    get_state(m, d, saved, mjSTATE_INTEGRATION);
    step(m, d);
    int over[12], clamped[12], any = 0;
    double sign[12];
    servo_torque(d, to_joint, tau);
    for (int j = 0; j < 12; j++) {
        over[j] = fabs(tau[j]) > tau_max[j];
        any |= over[j];
        clamped[j] = 0;
        sign[j] = 0.0;
    }
    if (!any)
        return;
    N[WBJ_N_SERVO_RESET] = 1;
    for (int pass = 0; pass < 12; pass++) {
        for (int j = 0; j < 12; j++) {
            clamped[j] |= over[j];
            if (over[j]) /* np.sign of a torque past its limit: +-1 */
                sign[j] = tau[j] > 0.0 ? 1.0 : (tau[j] < 0.0 ? -1.0 : 0.0);
        }
        set_state(m, d, saved, mjSTATE_INTEGRATION);
        for (int j = 0; j < 12; j++)
            if (clamped[j]) {
                d->eq_active[eq[j]] = 0;
                d->ctrl[act[j]] = sign[j] * tau_max[j];
            }
        step(m, d);
        servo_torque(d, to_joint, tau);
        any = 0;
        for (int j = 0; j < 12; j++) {
            if (clamped[j])
                tau[j] = sign[j] * tau_max[j];
            over[j] = fabs(tau[j]) > tau_max[j] && !clamped[j];
            any |= over[j];
        }
        if (!any)
            break;
    }
}

/* MujocoWorld._advance with the position servo and no delay: the period's steps toward
 * q_cmd + qd_cmd / bandwidth, their mean torque, the kinematics at the new pose. */
static void advance(void *const *io, const double *q_cmd, const double *qd_cmd)
{
    const mjModel *m = io[WBJ_IO_MODEL];
    mjData *d = io[WBJ_IO_DATA];
    double *D = io[WBJ_IO_D];
    long long *N = io[WBJ_IO_N];
    void (*kinematics)(const mjModel *, mjData *) = io[WBJ_IO_MJ_KINEMATICS];
    void (*com_pos)(const mjModel *, mjData *) = io[WBJ_IO_MJ_COM_POS];
    const long long n_sub = N[WBJ_N_N_SUB];
    double target[12], tau[12], tau_sum[12];
    for (int j = 0; j < 12; j++) {
        target[j] = q_cmd[j] + qd_cmd[j] / D[WBJ_D_BANDWIDTH];
        tau_sum[j] = 0.0;
    }
    for (long long i = 0; i < n_sub; i++) {
        physics_step(io, target, tau);
        for (int j = 0; j < 12; j++)
            tau_sum[j] = tau_sum[j] + tau[j];
    }
    kinematics(m, d);
    com_pos(m, d);
    N[WBJ_N_STEP_COUNT] += 1;
    for (int j = 0; j < 12; j++) /* the period's mean; x / 1 is x */
        D[WBJ_D_TAU + j] = n_sub == 1 ? tau_sum[j] : tau_sum[j] / (double)n_sub;
}

/* Steps 1-4 of period k: the state, the references, the tick, the drive's command. */
static int begin(void *const *io, long long k)
{
    const long long *N = io[WBJ_IO_N];
    double *s = io[WBJ_IO_STATE_S];
    ((state_function)io[WBJ_IO_STATE])(io[WBJ_IO_STATE_IO], 1);
    const double *x_b = s + N[WBJ_N_S_X_B], *R = s + N[WBJ_N_S_R_B], *q = s + N[WBJ_N_S_Q];
    double **arg = io[WBJ_IO_TICK_ARG], **res = io[WBJ_IO_TICK_RES];
    const double *row = (const double *)io[WBJ_IO_ROWS] + 6 * k;
    const double *hold = io[WBJ_IO_HOLD];
    const int tracked_com = (int)N[WBJ_N_TRACKED_COM];
    const double *com_ref = tracked_com ? row : hold, *swing_ref = tracked_com ? hold : row;
    for (int i = 0; i < 3; i++)
        arg[0][i] = x_b[i];
    for (int r = 0; r < 3; r++) /* the input is column-major */
        for (int c = 0; c < 3; c++)
            arg[1][3 * c + r] = R[3 * r + c];
    for (int j = 0; j < 12; j++)
        arg[2][j] = q[j];
    for (int i = 0; i < 6; i++) {
        arg[3][i] = com_ref[i];
        arg[4][i] = swing_ref[i];
    }
    ((casadi_function)io[WBJ_IO_TICK])((const double **)arg, res, io[WBJ_IO_TICK_IW],
                                       io[WBJ_IO_TICK_W], 0);
    if (!isfinite(res[3][0]))
        return WBJ_CODE_TICK_NOT_FINITE;
    /* Drive._command_native */
    double *dd = io[WBJ_IO_DRIVE_D], *qd = io[WBJ_IO_DRIVE_QD];
    for (int j = 0; j < 12; j++) {
        qd[j] = res[0][j];
        dd[N[WBJ_N_DR_Q_A] + j] = q[j];
    }
    if (N[WBJ_N_REANCHOR]) {
        const double *feet = s + N[WBJ_N_S_FEET], *force = s + N[WBJ_N_S_FORCE];
        for (int i = 0; i < 3; i++)
            dd[N[WBJ_N_DR_X_B] + i] = x_b[i];
        for (int i = 0; i < 9; i++)
            dd[N[WBJ_N_DR_R_B] + i] = R[i];
        for (int i = 0; i < 12; i++)
            dd[N[WBJ_N_DR_FEET] + i] = feet[i];
        for (int leg = 0; leg < 4; leg++)
            dd[N[WBJ_N_DR_FZ] + leg] = force[3 * leg + 2];
    }
    if (((io_function)io[WBJ_IO_COMMAND])(io[WBJ_IO_DRIVE_IO])) {
        ((casadi_function)io[WBJ_IO_KIN])((const double **)io[WBJ_IO_KIN_ARG], io[WBJ_IO_KIN_RES],
                                          io[WBJ_IO_KIN_IW], io[WBJ_IO_KIN_W], 0);
        if (k == N[WBJ_N_FORCE_HANDOFF])
            return WBJ_CODE_REANCHOR_PYTHON;
        if (((io_function)io[WBJ_IO_REANCHOR])(io[WBJ_IO_DRIVE_IO]))
            return WBJ_CODE_REANCHOR_PYTHON;
    }
    return WBJ_CODE_DONE;
}

static void copy(double *out, const double *in, int n)
{
    for (int i = 0; i < n; i++)
        out[i] = in[i];
}

/* Steps 5-6 of period N_NEXT, after begin: the log's row, the fall test, the world's step.
 * Returns FALLEN for a fall, COMMAND_NOT_FINITE (nothing done), else DONE. */
int wbj_mj_finish(void *const *io)
{
    long long *N = io[WBJ_IO_N];
    const double *D = io[WBJ_IO_D];
    const long long k = N[WBJ_N_NEXT];
    const double *s = io[WBJ_IO_STATE_S], *q_cmd = io[WBJ_IO_Q_CMD];
    double *const *res = io[WBJ_IO_TICK_RES];
    const double *qd = res[0];
    for (int j = 0; j < 12; j++) /* World._check */
        if (!isfinite(q_cmd[j]) || !isfinite(qd[j]))
            return WBJ_CODE_COMMAND_NOT_FINITE;
    const double *x_b = s + N[WBJ_N_S_X_B], *R = s + N[WBJ_N_S_R_B];
    const double body_height = x_b[2] - 0.0; /* over the plane, the ground's height 0 */
    const int non_foot = s[N[WBJ_N_S_NON_FOOT]] != 0.0;
    copy((double *)io[WBJ_IO_LOG_ACTUAL] + 3 * k, res[N[WBJ_N_TRACKED_COM] ? 1 : 2], 3);
    copy((double *)io[WBJ_IO_LOG_COM] + 3 * k, res[1], 3);
    copy((double *)io[WBJ_IO_LOG_Q_A] + 12 * k, s + N[WBJ_N_S_Q], 12);
    copy((double *)io[WBJ_IO_LOG_Q_CMD] + 12 * k, q_cmd, 12);
    copy((double *)io[WBJ_IO_LOG_QD_CMD] + 12 * k, qd, 12);
    copy((double *)io[WBJ_IO_LOG_TAU] + 12 * k, D + WBJ_D_TAU, 12);
    copy((double *)io[WBJ_IO_LOG_X_B] + 3 * k, x_b, 3);
    ((double *)io[WBJ_IO_LOG_BODY_HEIGHT])[k] = body_height;
    copy((double *)io[WBJ_IO_LOG_R_B] + 9 * k, R, 9);
    copy((double *)io[WBJ_IO_LOG_CONTACT_FORCE] + 12 * k, s + N[WBJ_N_S_FORCE], 12);
    copy((double *)io[WBJ_IO_LOG_CONTACT_POINT] + 12 * k, s + N[WBJ_N_S_POINT], 12);
    ((unsigned char *)io[WBJ_IO_LOG_NON_FOOT])[k] = (unsigned char)non_foot;
    const int fallen = non_foot || R[8] < D[WBJ_D_COS_MAX_TILT] ||
                       body_height < D[WBJ_D_MIN_HEIGHT];
    advance(io, q_cmd, qd);
    N[WBJ_N_NEXT] = k + 1;
    return fallen ? WBJ_CODE_FALLEN : WBJ_CODE_DONE;
}

/* One control period of the world alone (MujocoWorld._advance, the position servo without
 * delay): the servo toward q_cmd, qd_cmd (12 each), the period's mean torque into D_TAU. Only the
 * world's slots of `io` are read (the model, the data, D, N, the saved state, MuJoCo's
 * functions). Returns 0. */
int wbj_mj_advance(void *const *io, const double *q_cmd, const double *qd_cmd)
{
    advance(io, q_cmd, qd_cmd);
    return WBJ_CODE_DONE;
}

/* Periods N_NEXT, ... up to k_end (excluded). Returns DONE at k_end; FALLEN after a period
 * that fell, with `report_fall`; or what is left to Python in period N_NEXT. */
int wbj_mj_loop(void *const *io, long long k_end, int report_fall)
{
    long long *N = io[WBJ_IO_N];
    while (N[WBJ_N_NEXT] < k_end) {
        const int begun = begin(io, N[WBJ_N_NEXT]);
        if (begun != WBJ_CODE_DONE)
            return begun;
        const int done = wbj_mj_finish(io);
        if (done == WBJ_CODE_COMMAND_NOT_FINITE || (done == WBJ_CODE_FALLEN && report_fall))
            return done;
    }
    return WBJ_CODE_DONE;
}
