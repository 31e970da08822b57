/* The MuJoCo world's measured state read from its mjData, compiled.
 *
 * The same arithmetic as the Python form in wbj/sim/mujoco_world.py (MujocoWorld._read_state
 * with the elliptic friction cone, whose constraint force rows are the contact-frame forces),
 * operation for operation and in the same order, in IEEE-754 double precision, compiled with
 * -ffp-contract=off: bitwise the Python form's (tests/test_native_world.py). The body's angular
 * velocity (numpy's R @ qvel[3:6]) stays in Python. Built against the headers of the mujoco
 * wheel it runs with (their struct layout), calling no MuJoCo function.
 *
 * Every pointer comes from one table, `io` (WBJ_IO_* below): the mjData, the state block `s`
 * (WBJ_S_*), the integer maps `m` (WBJ_M_*) and the feet's contact flags. The enums below are
 * the layout; wbj/native/__init__.py reads it from them. Units: m, rad, m/s, rad/s, N.
 */
#include <mujoco/mujoco.h>

enum {
    WBJ_IO_DATA = 0,       /* the mjData */
    WBJ_IO_S = 1,          /* the state block */
    WBJ_IO_M = 2,          /* the int64 maps */
    WBJ_IO_IN_CONTACT = 3, /* (4) bool */
    WBJ_IO_SIZE = 4,
};

enum {
    WBJ_S_X_B = 0,     /* (3) the body's position */
    WBJ_S_R_B = 3,     /* (9) world-from-body rotation, row-major */
    WBJ_S_V_B = 12,    /* (3) (0 with a fixed base) */
    WBJ_S_FEET = 15,   /* (12) foot sites, world, rows */
    WBJ_S_FORCE = 27,  /* (12) ground force on each foot, rows */
    WBJ_S_POINT = 39,  /* (12) contact points, rows (airborne: x, y of the foot, z 0) */
    WBJ_S_Q = 51,      /* (12) joint angles */
    WBJ_S_QD = 63,     /* (12) joint velocities */
    WBJ_S_NON_FOOT = 75, /* 1.0 or 0.0 */
    WBJ_S_SIZE = 76,
};

enum {
    WBJ_M_N_GEOM = 0, /* n_geom: entries of each geom map below */
    WBJ_M_BODY = 1,   /* the robot's root body */
    WBJ_M_FIXED = 2,  /* 1: the base is welded (fix_base) */
    WBJ_M_SITES = 3,  /* (4) the foot sites, LEGS order */
    WBJ_M_QADR = 7,   /* (12) the joints' qpos addresses */
    WBJ_M_VADR = 19,  /* (12) their dof addresses */
    WBJ_M_GEOM_LEG = 31, /* (n_geom) the leg of a foot geom, -1 for any other; then */
                         /* (n_geom) 1 for a ground geom, 0 else */
};

/* One state read. `valid`: the contacts' constraint forces belong to the contacts (the world's
 * _contacts_valid; else every contact counts as carrying none). Returns 0. */
int wbj_mj_state(void *const *io, int valid)
{
    const mjData *d = io[WBJ_IO_DATA];
    double *s = io[WBJ_IO_S];
    const long long *m = io[WBJ_IO_M];
    unsigned char *in_contact = io[WBJ_IO_IN_CONTACT];
    const long long n_geom = m[WBJ_M_N_GEOM], body = m[WBJ_M_BODY];
    const long long *geom_leg = m + WBJ_M_GEOM_LEG, *ground = geom_leg + n_geom;
    for (int i = 0; i < 3; i++)
        s[WBJ_S_X_B + i] = d->xpos[3 * body + i];
    for (int i = 0; i < 9; i++)
        s[WBJ_S_R_B + i] = d->xmat[9 * body + i];
    for (int i = 0; i < 3; i++)
        s[WBJ_S_V_B + i] = m[WBJ_M_FIXED] ? 0.0 : d->qvel[i];
    double *feet = s + WBJ_S_FEET;
    for (int leg = 0; leg < 4; leg++)
        for (int i = 0; i < 3; i++)
            feet[3 * leg + i] = d->site_xpos[3 * m[WBJ_M_SITES + leg] + i];
    for (int j = 0; j < 12; j++) {
        s[WBJ_S_Q + j] = d->qpos[m[WBJ_M_QADR + j]];
        s[WBJ_S_QD + j] = d->qvel[m[WBJ_M_VADR + j]];
    }
    double force[4][3] = {{0.0}}, point[4][3] = {{0.0}}, normal[4] = {0.0, 0.0, 0.0, 0.0};
    int non_foot = 0;
    for (int i = 0; i < d->ncon; i++) {
        const mjContact *c = d->contact + i;
        const int g1 = c->geom[0], g2 = c->geom[1];
        const int ground_first = g1 >= 0 && g1 < n_geom && ground[g1];
        const int g = ground_first ? g2 : g1, other = ground_first ? g1 : g2;
        const int leg = (g >= 0 && g < n_geom) ? (int)geom_leg[g] : -1;
        const int on_ground = other >= 0 && other < n_geom && ground[other];
        const double *f_local = (valid && c->efc_address >= 0) ? d->efc_force + c->efc_address
                                                                : 0;
        if (leg < 0 || !on_ground) { /* body, upper leg, shin, or the robot on itself */
            if (!non_foot) {
                const double fn = f_local ? f_local[0] : 0.0;
                non_foot = c->dist <= 0.0 || fn > 0.0;
            }
            continue;
        }
        if (!f_local)
            continue;
        const double fa = f_local[0], fb = f_local[1], fc = f_local[2];
        const double *fr = c->frame;
        const double n0 = fr[0], n1 = fr[1], n2 = fr[2], t0 = fr[3], t1 = fr[4], t2 = fr[5],
                     s0 = fr[6], s1 = fr[7], s2 = fr[8];
        const double w0 = fa * n0 + fb * t0 + fc * s0; /* the force of geom1 on geom2 */
        const double w1 = fa * n1 + fb * t1 + fc * s1;
        const double w2 = fa * n2 + fb * t2 + fc * s2;
        double *f = force[leg];
        if (ground_first) {
            f[0] = f[0] + w0, f[1] = f[1] + w1, f[2] = f[2] + w2;
        } else {
            f[0] = f[0] - w0, f[1] = f[1] - w1, f[2] = f[2] - w2;
        }
        if (fa > 0.0) { /* the ground's surface point: the midpoint moved half the distance */
            const double half = (ground_first ? -0.5 : 0.5) * c->dist;
            double *p = point[leg];
            p[0] += fa * (c->pos[0] + half * n0);
            p[1] += fa * (c->pos[1] + half * n1);
            p[2] += fa * (c->pos[2] + half * n2);
            normal[leg] += fa;
        }
    }
    for (int leg = 0; leg < 4; leg++) {
        double *out = s + WBJ_S_FORCE + 3 * leg, *pt = s + WBJ_S_POINT + 3 * leg;
        out[0] = force[leg][0], out[1] = force[leg][1], out[2] = force[leg][2];
        if (normal[leg] > 0.0) {
            pt[0] = point[leg][0] / normal[leg];
            pt[1] = point[leg][1] / normal[leg];
            pt[2] = point[leg][2] / normal[leg];
        } else { /* airborne: the foot over the ground (z: the caller's ground) */
            pt[0] = feet[3 * leg], pt[1] = feet[3 * leg + 1], pt[2] = 0.0;
        }
        in_contact[leg] = normal[leg] > 0.0;
    }
    s[WBJ_S_NON_FOOT] = non_foot ? 1.0 : 0.0;
    return 0;
}
