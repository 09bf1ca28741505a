#include "rl/policy_export_c.h"

namespace gridrl::rl {

// Written once here, in C, so that an inverter's firmware can take it as it is. Every
// operation is the one gridrl's environment and dead-band actor perform, in the same order and
// precision (the mean action in single precision, the setpoints in double), so that the results
// are gridrl's bit for bit; check.c proves it on evaluate's own steps.
const char* const kPolicyHeaderC =
    R"C(/* gridrl_policy.h: an inverter's learned control law, as `gridrl export` wrote it (C99, only
 * <math.h>). Parameters: gridrl_inverters.h, written beside this file.
 *
 * Once per control step, with its own measured voltage v_pu (pu), the PV power available
 * p_avail_kw and its own load (kW, kvar), each inverter moves its setpoints (injected kW, kvar):
 *
 *   x   = (v_pu - 1) / 0.05
 *   a_Q = -g_hi relu(x - b_hi) + g_lo relu(-b_lo - x)      absorb above 1 + 0.05 b_hi,
 *                                                          inject below 1 - 0.05 b_lo
 *   a_P =  r relu(b_P - x) - c relu(x - b_P)               curtail above 1 + 0.05 b_P
 *   P  <- P + dp_max S clip(a_P, -1, 1) + (load kW change since the last step)
 *   Q  <- Q + dq_max S clip(a_Q, -1, 1) + (load kvar change since the last step)
 *   P into [0, p_avail_kw], then Q into [-sqrt(S^2 - P^2), sqrt(S^2 - P^2)]
 *
 * The results equal gridrl's bit for bit when compiled without -ffast-math and without
 * floating-point contraction (the ISO modes, e.g. -std=c99, turn it off in GCC and Clang).
 */
#ifndef GRIDRL_POLICY_H
#define GRIDRL_POLICY_H

#include <math.h>

typedef struct {
  const char *load;  /* the load the inverter sits behind */
  double s_kva;      /* rating S */
  double p_rated_kw; /* rated PV power */
  /* Gains and thresholds, in units of x = (V - 1) / 0.05 and of one action (single precision:
   * these are the values the policy computes with). */
  float g_hi, b_hi, g_lo, b_lo, c, b_p, r;
} gridrl_inverter;

typedef struct {
  double dp_max_frac; /* P change per unit action, fraction of S */
  double dq_max_frac; /* Q change per unit action, fraction of S */
  int q_only;         /* 1: P is held at the available power */
} gridrl_limits;

typedef struct {
  double p_kw, q_kvar;                 /* setpoints in force (injected) */
  double prev_load_kw, prev_load_kvar; /* the load at the last step */
} gridrl_state;

/* The state an inverter starts from: at the available power, unity power factor. */
static inline gridrl_state gridrl_start(double p_avail_kw, double load_kw, double load_kvar) {
  gridrl_state s;
  s.p_kw = p_avail_kw;
  s.q_kvar = 0.0;
  s.prev_load_kw = load_kw;
  s.prev_load_kvar = load_kvar;
  return s;
}

static inline float gridrl_relu(float u) { return u > 0.0f ? u : 0.0f; }
static inline double gridrl_clamp(double v, double lo, double hi) {
  return v < lo ? lo : (hi < v ? hi : v);
}

/* The policy's actions (before clipping) at the measured voltage v_pu. */
static inline void gridrl_action(const gridrl_inverter *inv, double v_pu, double *a_p, double *a_q) {
  const float s_v = (float)((1.0 - v_pu) / 0.05);
  const float x = -s_v;
  const float absorb = (-inv->g_hi) * gridrl_relu(x - inv->b_hi);
  const float inject = inv->g_lo * gridrl_relu((-inv->b_lo) - x);
  const float back = inv->r * gridrl_relu(inv->b_p - x);
  const float curtail = inv->c * gridrl_relu(x - inv->b_p);
  *a_q = (double)(absorb + inject);
  *a_p = (double)(back - curtail);
}

/* One control step: the actions (into a_p, a_q when not NULL) and the new setpoints (into st). */
static inline void gridrl_step(const gridrl_inverter *inv, const gridrl_limits *lim, gridrl_state *st,
                        double v_pu, double p_avail_kw, double load_kw, double load_kvar,
                        double *a_p, double *a_q) {
  double ap, aq;
  gridrl_action(inv, v_pu, &ap, &aq);
  if (a_p) *a_p = ap;
  if (a_q) *a_q = aq;
  {
    const double s = inv->s_kva;
    const double cp = gridrl_clamp(isfinite(ap) ? ap : 0.0, -1.0, 1.0);
    const double cq = gridrl_clamp(isfinite(aq) ? aq : 0.0, -1.0, 1.0);
    const double p_target = lim->q_only ? p_avail_kw
                                        : st->p_kw + lim->dp_max_frac * s * cp +
                                              (load_kw - st->prev_load_kw);
    const double q_target =
        st->q_kvar + lim->dq_max_frac * s * cq + (load_kvar - st->prev_load_kvar);
    const double p = gridrl_clamp(isfinite(p_target) ? p_target : 0.0, 0.0, p_avail_kw);
    const double room = s * s - p * p;
    const double q_max = sqrt(0.0 < room ? room : 0.0);
    st->prev_load_kw = load_kw;
    st->prev_load_kvar = load_kvar;
    st->p_kw = p;
    st->q_kvar = gridrl_clamp(isfinite(q_target) ? q_target : 0.0, -q_max, q_max);
  }
}

#endif /* GRIDRL_POLICY_H */
)C";

const char* const kCheckProgramC =
    R"C(/* check.c: replays check_vectors.csv (gridrl evaluate's own steps of the policy) through
 * gridrl_policy.h and compares every action and setpoint with gridrl's, bit for bit. Each
 * inverter's state is carried from step to step within an episode, as on the feeder: only the
 * voltage, the available power and the load come from the file.
 *
 *   cc -std=c99 -O2 -o check check.c -lm && ./check check_vectors.csv
 *
 * Prints "ok: N steps of M inverters" and exits 0, or names the first differences and exits 1.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gridrl_inverters.h"

enum { kColumns = 15 };

int main(int argc, char **argv) {
  const char *path = argc > 1 ? argv[1] : "check_vectors.csv";
  FILE *f = fopen(path, "r");
  char line[2048];
  gridrl_state state[GRIDRL_INVERTER_COUNT];
  long episode_of[GRIDRL_INVERTER_COUNT];
  long rows = 0, mismatches = 0;
  int i;
  if (!f) {
    fprintf(stderr, "check: cannot open %s\n", path);
    return 2;
  }
  for (i = 0; i < GRIDRL_INVERTER_COUNT; ++i) episode_of[i] = -1;
  if (!fgets(line, sizeof line, f)) {
    fprintf(stderr, "check: %s is empty\n", path);
    return 2;
  }
  while (fgets(line, sizeof line, f)) {
    double v[kColumns];
    char *p = line;
    int k;
    long episode;
    int inv;
    double a_p, a_q;
    for (k = 0; k < kColumns; ++k) {
      v[k] = strtod(p, &p);
      if (*p == ',') ++p;
    }
    episode = (long)v[0];
    inv = (int)v[2];
    if (inv < 0 || inv >= GRIDRL_INVERTER_COUNT) {
      fprintf(stderr, "check: %s row %ld: inverter %d is not in gridrl_inverters.h\n", path,
              rows + 1, inv);
      return 2;
    }
    if (episode_of[inv] != episode) { /* an episode starts from the recorded setpoints */
      episode_of[inv] = episode;
      state[inv].p_kw = v[4];
      state[inv].q_kvar = v[5];
      state[inv].prev_load_kw = v[6];
      state[inv].prev_load_kvar = v[7];
    }
    if (state[inv].p_kw != v[4] || state[inv].q_kvar != v[5]) {
      if (mismatches++ < 5) fprintf(stderr, "row %ld: the carried setpoints differ\n", rows + 1);
    }
    gridrl_step(&gridrl_inverters[inv], &gridrl_policy_limits, &state[inv], v[3], v[8], v[9],
                v[10], &a_p, &a_q);
    if (a_p != v[11] || a_q != v[12] || state[inv].p_kw != v[13] || state[inv].q_kvar != v[14]) {
      if (mismatches++ < 5) {
        fprintf(stderr,
                "row %ld (episode %ld, step %ld, inverter %d): actions %a %a, setpoints %a %a; "
                "gridrl %a %a, %a %a\n",
                rows + 1, episode, (long)v[1], inv, a_p, a_q, state[inv].p_kw,
                state[inv].q_kvar, v[11], v[12], v[13], v[14]);
      }
    }
    ++rows;
  }
  fclose(f);
  if (mismatches > 0) {
    fprintf(stderr, "check: %ld of %ld steps differ from gridrl\n", mismatches, rows);
    return 1;
  }
  printf("ok: %ld inverter-steps of %d inverters equal gridrl's bit for bit\n", rows,
         GRIDRL_INVERTER_COUNT);
  return 0;
}
)C";

}  // namespace gridrl::rl
