/* The few MuJoCo calls armcheck needs, compiled against the wheel's own
 * headers so that every mjModel / mjData field is read at the offset of the
 * installed version (Rust sees only these functions and plain arrays). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <mujoco/mujoco.h>

typedef struct {
  mjModel* m;
  mjData* d;
} ac_sim;

const char* ac_version(void) { return mj_versionString(); }

/* MuJoCo prints warnings on stdout by default, which would break armcheck's
 * one-JSON-document stdout: send them to stderr. */
static void ac_warning_to_stderr(const char* msg) { fprintf(stderr, "MuJoCo: %s\n", msg); }

/* Compiles an in-memory URDF or MJCF document; NULL and a message on failure. */
ac_sim* ac_load(const char* name, const char* text, int len, char* err, int errsz) {
  mju_user_warning = ac_warning_to_stderr;
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  if (mj_addBufferVFS(&vfs, name, text, len) != 0) {
    strncpy(err, "could not add the document to MuJoCo's virtual file system", errsz - 1);
    err[errsz - 1] = 0;
    mj_deleteVFS(&vfs);
    return NULL;
  }
  mjModel* m = mj_loadXML(name, &vfs, err, errsz);
  mj_deleteVFS(&vfs);
  if (!m) return NULL;
  mjData* d = mj_makeData(m);
  if (!d) {
    mj_deleteModel(m);
    strncpy(err, "mj_makeData failed", errsz - 1);
    err[errsz - 1] = 0;
    return NULL;
  }
  ac_sim* s = (ac_sim*)malloc(sizeof(ac_sim));
  if (!s) {
    mj_deleteData(d);
    mj_deleteModel(m);
    return NULL;
  }
  s->m = m;
  s->d = d;
  return s;
}

void ac_free(ac_sim* s) {
  if (!s) return;
  mj_deleteData(s->d);
  mj_deleteModel(s->m);
  free(s);
}

/* nq, nv, nbody, njnt. */
void ac_sizes(const ac_sim* s, int out[4]) {
  out[0] = s->m->nq;
  out[1] = s->m->nv;
  out[2] = s->m->nbody;
  out[3] = s->m->njnt;
}

int ac_joint_id(const ac_sim* s, const char* name) { return mj_name2id(s->m, mjOBJ_JOINT, name); }

const char* ac_joint_name(const ac_sim* s, int j) { return mj_id2name(s->m, mjOBJ_JOINT, j); }

const char* ac_body_name(const ac_sim* s, int b) { return mj_id2name(s->m, mjOBJ_BODY, b); }

/* ints: type, qposadr, dofadr, bodyid, limited.
 * reals: axis[3] (in the body frame), range[2], damping, armature, frictionloss. */
void ac_joint_info(const ac_sim* s, int j, int ints[5], double reals[8]) {
  const mjModel* m = s->m;
  int dof = m->jnt_dofadr[j];
  ints[0] = m->jnt_type[j];
  ints[1] = m->jnt_qposadr[j];
  ints[2] = dof;
  ints[3] = m->jnt_bodyid[j];
  ints[4] = m->jnt_limited[j];
  for (int k = 0; k < 3; k++) reals[k] = m->jnt_axis[3 * j + k];
  reals[3] = m->jnt_range[2 * j];
  reals[4] = m->jnt_range[2 * j + 1];
  reals[5] = m->dof_damping[dof];
  reals[6] = m->dof_armature[dof];
  reals[7] = m->dof_frictionloss[dof];
}

/* After a forward pass: parent id, and reals = mass, xpos[3], xquat[4] (w x y z),
 * xipos[3], ximat[9] (row-major), principal inertia[3]. */
int ac_body_info(const ac_sim* s, int b, double reals[23]) {
  const mjModel* m = s->m;
  const mjData* d = s->d;
  reals[0] = m->body_mass[b];
  for (int k = 0; k < 3; k++) reals[1 + k] = d->xpos[3 * b + k];
  for (int k = 0; k < 4; k++) reals[4 + k] = d->xquat[4 * b + k];
  for (int k = 0; k < 3; k++) reals[8 + k] = d->xipos[3 * b + k];
  for (int k = 0; k < 9; k++) reals[11 + k] = d->ximat[9 * b + k];
  for (int k = 0; k < 3; k++) reals[20 + k] = m->body_inertia[3 * b + k];
  return m->body_parentid[b];
}

/* Timestep, integrator (mjtIntegrator), gravity, and features switched off
 * (mjtDisableBit flags, or-ed into the model's). */
void ac_set_options(ac_sim* s, double timestep, int integrator, const double gravity[3],
                    int disable) {
  s->m->opt.timestep = timestep;
  s->m->opt.integrator = integrator;
  for (int k = 0; k < 3; k++) s->m->opt.gravity[k] = gravity[k];
  s->m->opt.disableflags |= disable;
}

void ac_set_gravity(ac_sim* s, const double gravity[3]) {
  for (int k = 0; k < 3; k++) s->m->opt.gravity[k] = gravity[k];
}

void ac_set_timestep(ac_sim* s, double timestep) { s->m->opt.timestep = timestep; }

/* qpos (nq), qvel (nv), qfrc_applied (nv); time reset to 0 by ac_reset. */
void ac_write(ac_sim* s, const double* qpos, const double* qvel, const double* applied) {
  memcpy(s->d->qpos, qpos, sizeof(double) * s->m->nq);
  memcpy(s->d->qvel, qvel, sizeof(double) * s->m->nv);
  memcpy(s->d->qfrc_applied, applied, sizeof(double) * s->m->nv);
}

void ac_read(const ac_sim* s, double* qpos, double* qvel) {
  memcpy(qpos, s->d->qpos, sizeof(double) * s->m->nq);
  memcpy(qvel, s->d->qvel, sizeof(double) * s->m->nv);
}

void ac_reset(ac_sim* s) { mj_resetData(s->m, s->d); }

void ac_forward(ac_sim* s) { mj_forward(s->m, s->d); }

void ac_step(ac_sim* s) { mj_step(s->m, s->d); }

/* After a forward pass: dense M (nv x nv, row-major, armature included). */
void ac_full_m(const ac_sim* s, double* dst) {
#if mjVERSION_HEADER >= 4000000
  mj_fullM(s->m, s->d, dst);
#else
  /* 3.x: mj_fullM(m, dst, M) from the sparse qM. */
  mj_fullM(s->m, dst, s->d->qM);
#endif
}

/* After a forward pass: qfrc_bias = C(q, q̇) q̇ + G(q) (nv). */
void ac_bias(const ac_sim* s, double* dst) {
  memcpy(dst, s->d->qfrc_bias, sizeof(double) * s->m->nv);
}

/* After a forward pass: qacc (nv). */
void ac_qacc(const ac_sim* s, double* dst) { memcpy(dst, s->d->qacc, sizeof(double) * s->m->nv); }

/* Number of warnings of any kind raised so far. */
int ac_warnings(const ac_sim* s) {
  int n = 0;
  for (int k = 0; k < mjNWARNING; k++) n += s->d->warning[k].number;
  return n;
}
