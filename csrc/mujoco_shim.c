/* The few MuJoCo calls armcheck needs, compiled against the wheel's own
 * headers so that every mjModel / mjData field is read at the offset of the
 * installed version (Rust sees only these functions and plain arrays). */
#include <math.h>
#include <pthread.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <mujoco/mujoco.h>

#define AC_MESSAGE 1000

typedef struct {
  mjModel* m;
  mjData* d;
  /* Set once a MuJoCo call ended in mju_error: the data may be half
   * updated (its stack marked), so no MuJoCo call is made on it again. */
  int failed;
  char message[AC_MESSAGE];
} ac_sim;

const char* ac_version(void) { return mj_versionString(); }

/* The version of the headers this file was compiled with, and the version of
 * the library loaded at run time: MuJoCo's structures change between
 * versions, so the two must be equal (checked before the first model). */
int ac_header_version(void) { return mjVERSION_HEADER; }

int ac_library_version(void) { return mj_version(); }

/* MuJoCo prints warnings on stdout by default, which would break armcheck's
 * one-JSON-document stdout: send them to stderr. */
static void ac_warning_to_stderr(const char* msg) { fprintf(stderr, "MuJoCo: %s\n", msg); }

/* Fatal errors (mju_error: e.g. "mj_stackAlloc: out of memory"). MuJoCo's
 * default handler prints on stdout, waits for Enter and exits. Ours jumps
 * back to the guarded shim call that is running on this thread (AC_GUARD):
 * the jump crosses only C frames of MuJoCo's engine and of this file, never
 * a Rust frame (MuJoCo calls no Rust code), and the sim is marked failed.
 * MuJoCo's XML compiler installs its own handler while it runs, so errors in
 * mj_loadXML come back through its error string as before. Outside a
 * guarded call (which this file never makes) the message goes to stderr and
 * the process exits with armcheck's error status 1. */
static _Thread_local jmp_buf* ac_jump = NULL;
static _Thread_local char ac_error_text[AC_MESSAGE];

static void ac_error(const char* msg) {
  if (ac_jump) {
    strncpy(ac_error_text, msg, AC_MESSAGE - 1);
    ac_error_text[AC_MESSAGE - 1] = 0;
    longjmp(*ac_jump, 1);
  }
  fprintf(stderr, "MuJoCo: fatal error: %s\n", msg);
  exit(1);
}

static pthread_once_t ac_handlers_once = PTHREAD_ONCE_INIT;

static void ac_install_handlers(void) {
  mju_user_warning = ac_warning_to_stderr;
  mju_user_error = ac_error;
}

/* Runs CALL on sim S under the error guard: 0 when it returned, 1 when MuJoCo
 * raised an error (message in S->message, S marked failed) or S had failed. */
#define AC_GUARD(S, CALL)                                         \
  do {                                                            \
    if ((S)->failed) return 1;                                    \
    jmp_buf here;                                                 \
    jmp_buf* outer = ac_jump;                                     \
    if (setjmp(here) != 0) {                                      \
      ac_jump = outer;                                            \
      (S)->failed = 1;                                            \
      strncpy((S)->message, ac_error_text, AC_MESSAGE - 1);       \
      (S)->message[AC_MESSAGE - 1] = 0;                           \
      return 1;                                                   \
    }                                                             \
    ac_jump = &here;                                              \
    CALL;                                                         \
    ac_jump = outer;                                              \
    return 0;                                                     \
  } while (0)

/* Compiles an in-memory URDF or MJCF document; NULL and a message on failure. */
static int ac_make_data(ac_sim* s) { AC_GUARD(s, s->d = mj_makeData(s->m)); }

ac_sim* ac_load(const char* name, const char* text, int len, char* err, int errsz) {
  pthread_once(&ac_handlers_once, ac_install_handlers);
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
  ac_sim* s = (ac_sim*)calloc(1, sizeof(ac_sim));
  if (!s) {
    mj_deleteModel(m);
    strncpy(err, "out of memory", errsz - 1);
    err[errsz - 1] = 0;
    return NULL;
  }
  s->m = m;
  if (ac_make_data(s) != 0 || !s->d) {
    snprintf(err, errsz, "mj_makeData failed: %s", s->failed ? s->message : "no data");
    if (s->d) mj_deleteData(s->d);
    mj_deleteModel(m);
    free(s);
    return NULL;
  }
  return s;
}

/* The message of the error that failed the sim. */
const char* ac_error_message(const ac_sim* s) { return s->message; }

void ac_free(ac_sim* s) {
  if (!s) return;
  /* Plain frees, safe on a failed sim. */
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

/* qpos (nq), qvel (nv), qfrc_applied (nv). */
void ac_write(ac_sim* s, const double* qpos, const double* qvel, const double* applied) {
  memcpy(s->d->qpos, qpos, sizeof(double) * s->m->nq);
  memcpy(s->d->qvel, qvel, sizeof(double) * s->m->nv);
  memcpy(s->d->qfrc_applied, applied, sizeof(double) * s->m->nv);
}

void ac_read(const ac_sim* s, double* qpos, double* qvel) {
  memcpy(qpos, s->d->qpos, sizeof(double) * s->m->nq);
  memcpy(qvel, s->d->qvel, sizeof(double) * s->m->nv);
}

/* mj_forward, mj_step and mj_fullM under the error guard: 0, or 1 on a
 * MuJoCo error (see ac_error_message). */
int ac_forward(ac_sim* s) { AC_GUARD(s, mj_forward(s->m, s->d)); }

int ac_step(ac_sim* s) { AC_GUARD(s, mj_step(s->m, s->d)); }

int ac_warnings(const ac_sim* s);

/* The plant's step in one call (q and q̇ stay as MuJoCo holds them): the n
 * chain torques tau into qfrc_applied[dofadr[i]], ac_step, then
 * q[i] = qpos[qposadr[i]] and qd[i] = qvel[dofadr[i]]. The addresses are the
 * model's own, checked in range when the joints were located. 0; 1 on a
 * MuJoCo error (nothing read back); 2 when a value read back is not finite
 * or MuJoCo has raised a warning (see ac_warnings). */
int ac_plant_step(ac_sim* s, int n, const int* qposadr, const int* dofadr, const double* tau,
                  double* q, double* qd) {
  for (int i = 0; i < n; i++) s->d->qfrc_applied[dofadr[i]] = tau[i];
  if (ac_step(s) != 0) return 1;
  int finite = 1;
  for (int i = 0; i < n; i++) {
    q[i] = s->d->qpos[qposadr[i]];
    qd[i] = s->d->qvel[dofadr[i]];
    finite &= isfinite(q[i]) && isfinite(qd[i]);
  }
  return finite && ac_warnings(s) == 0 ? 0 : 2;
}

/* After a forward pass: dense M (nv x nv, row-major, armature included). */
int ac_full_m(ac_sim* s, double* dst) {
#if mjVERSION_HEADER >= 4000000
  AC_GUARD(s, mj_fullM(s->m, s->d, dst));
#else
  /* 3.x: mj_fullM(m, dst, M) from the sparse qM. */
  AC_GUARD(s, mj_fullM(s->m, dst, s->d->qM));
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
