/* The virtual coupling between a finger opening and the robot gripper's opening, the law the Rust
 * core implements too (spec/vectors/haptic_coupling.json holds the vectors both pass):
 *     F = clamp(-s*K_h*(x_f - x_g) - s*B_h*(v_f - v_g), -f_max, f_max)
 * x_f: index-thumb distance [m], x_g: gripper opening [m], F [N] positive pushing the fingers apart,
 * s: gain scale in [0, 1] (the host lowers it to fade the coupling in). Single precision, as the
 * Cortex-M4F computes it. */
#ifndef HAPSUIT_HAPTIC_COUPLING_H
#define HAPSUIT_HAPTIC_COUPLING_H

#include <stdbool.h>

typedef struct {
    float k_h_n_per_m;   /* coupling stiffness K_h */
    float b_h_n_s_per_m; /* coupling damping B_h */
    float f_max_n;       /* force limit, > 0 */
    float gain_scale;    /* s */
} haptic_coupling_t;

float haptic_coupling_force_n(const haptic_coupling_t *c, float x_f_m, float v_f_m_s, float x_g_m,
                              float v_g_m_s);
/* The same law one-sided, F in [0, f_max] (an object between the gripper's fingers only pushes
 * them apart): for set-points in push mode, the force reflection of spec/haptics.md. */
float haptic_push_force_n(const haptic_coupling_t *c, float x_f_m, float v_f_m_s, float x_g_m, float v_g_m_s);
/* The passivity controller of Ryu and Hannaford (2002) on a push force (hapsuit_core's
 * PassivityController): *energy_j += F v T; while it is positive, damping -alpha v with
 * alpha = E / (T v^2), the push only reduced (never below 0), takes the excess out. */
float haptic_passivity_step(float *energy_j, float force_n, float v_f_m_s, float period_s);
/* The start of a push at the finger (hapsuit_core's PushEntry): a set-point wall that arrives
 * inside the finger (the touch is known a round trip after the finger closed past the object) is
 * rendered at the finger, and follows the finger out as it opens, back to the set-point's wall. */
typedef struct {
    float offset_m; /* how far inside the set-point's wall the rendered one is, >= 0 */
    bool active;    /* the previous tick rendered a push */
} haptic_push_entry_t;
/* The wall to render for the set-point's x_wall_m with the finger at x_f_m. */
float haptic_push_wall_m(haptic_push_entry_t *e, float x_wall_m, float x_f_m);
float clampf(float v, float lo, float hi);

#endif
