#include "haptic_coupling.h"

float clampf(float v, float lo, float hi)
{
    if (v < lo) {
        return lo;
    }
    if (v > hi) {
        return hi;
    }
    return v;
}

float haptic_coupling_force_n(const haptic_coupling_t *c, float x_f_m, float v_f_m_s, float x_g_m,
                              float v_g_m_s)
{
    const float s = c->gain_scale;
    const float f = -s * c->k_h_n_per_m * (x_f_m - x_g_m) - s * c->b_h_n_s_per_m * (v_f_m_s - v_g_m_s);
    return clampf(f, -c->f_max_n, c->f_max_n);
}

float haptic_push_force_n(const haptic_coupling_t *c, float x_f_m, float v_f_m_s, float x_g_m, float v_g_m_s)
{
    const float f = haptic_coupling_force_n(c, x_f_m, v_f_m_s, x_g_m, v_g_m_s);
    return f > 0.0f ? f : 0.0f;
}

float haptic_passivity_step(float *energy_j, float force_n, float v_f_m_s, float period_s)
{
    const float e = *energy_j + force_n * v_f_m_s * period_s;
    if (e <= 0.0f || v_f_m_s == 0.0f) {
        *energy_j = e;
        return force_n;
    }
    const float alpha = e / (period_s * v_f_m_s * v_f_m_s);
    const float f = clampf(force_n - alpha * v_f_m_s, 0.0f, force_n > 0.0f ? force_n : 0.0f);
    *energy_j = e - (force_n - f) * v_f_m_s * period_s;
    return f;
}

float haptic_push_wall_m(haptic_push_entry_t *e, float x_wall_m, float x_f_m)
{
    const float depth = x_wall_m > x_f_m ? x_wall_m - x_f_m : 0.0f;
    e->offset_m = (e->active && e->offset_m < depth) ? e->offset_m : depth;
    e->active = true;
    return x_wall_m - e->offset_m;
}
