#include "haptic_loop.h"

#include "pinch_device.h"

#define TWO_PI 6.2831853f

/* The device's constants come from spec/pinch_device.toml through the generated pinch_device.h
 * (the simulator reads the same file). */
const haptic_params_t HAPTIC_PARAMS_DEFAULT = {
    /* the motor's encoder counts, through the gearhead, over the lever's arc */
    .counts_per_m = PINCH_ENCODER_COUNTS_PER_MOTOR_REV * PINCH_GEAR_RATIO / (TWO_PI * PINCH_LEVER_RADIUS_M),
    .x_f_at_zero_m = 0.0f,
    .velocity_cutoff_hz = 0.0f,
    .device_damping_n_s_per_m = PINCH_DAMPING_N_S_PER_M,
    .period_s = 0.001f,
    /* motor torque per ampere through the gearhead, over the lever */
    .force_n_per_a = PINCH_MOTOR_TORQUE_CONSTANT_N_M_PER_A * PINCH_GEAR_RATIO / PINCH_LEVER_RADIUS_M,
    .current_max_a = PINCH_CURRENT_MAX_A,
    .winding_ohm = PINCH_WINDING_OHM,
    .supply_v = PINCH_SUPPLY_V,
    .current_trip_a = PINCH_CURRENT_TRIP_A,
    .current_a_per_count = 3.3f / 4095.0f / 0.5f, /* driver's current sense: 0.5 V/A */
    .current_zero_count = 0u,
    .force_sensor_fitted = false,
    .force_n_per_count = 20.0f / 4095.0f,
    .force_zero_count = 2048u,
    .force_loop_gain = 2.0f,
    .render_delay_us = 0u,
    .extrapolate_max_us = 20000u,
    .watchdog_timeout_us = 100000u,
    .clutch_debounce_us = 5000u,
    .fault_hold_us = 500000u,
};

void haptic_loop_init(haptic_loop_t *l, const haptic_params_t *p)
{
    *l = (haptic_loop_t){0};
    l->p = *p;
    setpoint_queue_init(&l->setpoints);
}

bool haptic_gains_passive(const haptic_params_t *p, const haptic_coupling_t *c)
{
    const float b_h = c->b_h_n_s_per_m < 0.0f ? -c->b_h_n_s_per_m : c->b_h_n_s_per_m;
    return p->device_damping_n_s_per_m > c->k_h_n_per_m * p->period_s / 2.0f + b_h;
}

bool haptic_loop_on_setpoint(haptic_loop_t *l, const haptic_setpoint_t *sp, uint64_t arrival_us)
{
    if (sp->couple && !haptic_gains_passive(&l->p, &sp->coupling)) {
        l->refused_not_passive++;
        return false;
    }
    if (!setpoint_queue_push(&l->setpoints, sp)) {
        return false;
    }
    l->last_setpoint_arrival_us = arrival_us;
    l->have_setpoint = true;
    return true;
}

int32_t encoder_extend(int32_t *count, uint16_t *last16, uint16_t now16)
{
    *count += (int16_t)(uint16_t)(now16 - *last16);
    *last16 = now16;
    return *count;
}

static void update_kinematics(haptic_loop_t *l, const haptic_inputs_t *in)
{
    const float x = l->p.x_f_at_zero_m + (float)in->encoder_counts / l->p.counts_per_m;
    if (l->have_position && in->now_us > l->last_step_us) {
        const float dt_s = (float)(in->now_us - l->last_step_us) * 1e-6f;
        const float v_raw = (x - l->x_f_m) / dt_s;
        if (l->p.velocity_cutoff_hz > 0.0f) {
            const float tau_s = 1.0f / (TWO_PI * l->p.velocity_cutoff_hz);
            l->v_f_m_s += dt_s / (dt_s + tau_s) * (v_raw - l->v_f_m_s);
        } else {
            l->v_f_m_s = v_raw;
        }
    }
    l->x_f_m = x;
    l->last_step_us = in->now_us;
    l->have_position = true;
}

static bool debounce_clutch(haptic_loop_t *l, const haptic_inputs_t *in)
{
    if (in->clutch_pressed != l->clutch_raw_last) {
        l->clutch_raw_last = in->clutch_pressed;
        l->clutch_change_us = in->now_us;
    } else if (in->now_us - l->clutch_change_us >= l->p.clutch_debounce_us) {
        l->clutch_stable = in->clutch_pressed;
    }
    return l->clutch_stable;
}

static haptic_mode_t guard_mode(haptic_loop_t *l, const haptic_inputs_t *in, float current_meas_a)
{
    const float abs_i = current_meas_a < 0.0f ? -current_meas_a : current_meas_a;
    if (abs_i > l->p.current_trip_a) {
        l->fault_until_us = in->now_us + l->p.fault_hold_us;
        if (!l->fault_active) {
            l->overcurrent_trips++;
        }
        l->fault_active = true;
    }
    if (l->fault_active && in->now_us < l->fault_until_us) {
        return HAPTIC_OVERCURRENT;
    }
    l->fault_active = false;
    if (!l->have_setpoint) {
        return HAPTIC_IDLE;
    }
    if (in->now_us - l->last_setpoint_arrival_us > l->p.watchdog_timeout_us) {
        return HAPTIC_WATCHDOG;
    }
    if (l->clutch_stable) {
        return HAPTIC_CLUTCH;
    }
    return HAPTIC_RUNNING;
}

void haptic_loop_step(haptic_loop_t *l, const haptic_inputs_t *in, haptic_outputs_t *out)
{
    update_kinematics(l, in);
    *out = (haptic_outputs_t){0};
    out->x_f_m = l->x_f_m;
    out->v_f_m_s = l->v_f_m_s;
    out->clutch = debounce_clutch(l, in);
    if (l->p.force_sensor_fitted) {
        out->force_meas_n = ((float)in->force_adc - (float)l->p.force_zero_count) * l->p.force_n_per_count;
    }
    const float current_meas_a =
        ((float)in->current_adc - (float)l->p.current_zero_count) * l->p.current_a_per_count;
    out->current_meas_a = current_meas_a;

    out->mode = guard_mode(l, in, current_meas_a);
    if (out->mode == HAPTIC_WATCHDOG && l->last_mode != HAPTIC_WATCHDOG) {
        l->watchdog_trips++;
    }
    l->last_mode = out->mode;

    haptic_setpoint_t g = {0};
    const uint64_t t_render = in->now_us > l->p.render_delay_us ? in->now_us - l->p.render_delay_us : 0u;
    if (setpoint_queue_sample(&l->setpoints, t_render, l->p.extrapolate_max_us, &g)) {
        out->x_g_m = g.x_g_m;
        out->v_g_m_s = g.v_g_m_s;
        if (out->mode == HAPTIC_RUNNING && !g.couple) {
            out->mode = HAPTIC_IDLE;
        }
    }
    if (out->mode != HAPTIC_RUNNING || !g.push) {
        l->push_entry = (haptic_push_entry_t){0}; /* the next push starts afresh */
    }
    if (out->mode != HAPTIC_RUNNING) {
        return; /* motor off: enable low, duty 0, no force */
    }
    /* push mode: the one-sided law from a wall started at the finger, through the passivity
     * controller (spec/haptics.md) */
    float f_n;
    if (g.push) {
        const float wall_m = haptic_push_wall_m(&l->push_entry, g.x_g_m, l->x_f_m);
        f_n = haptic_passivity_step(&l->passivity_energy_j,
                                    haptic_push_force_n(&g.coupling, l->x_f_m, l->v_f_m_s, wall_m, g.v_g_m_s),
                                    l->v_f_m_s, l->p.period_s);
    } else {
        f_n = haptic_coupling_force_n(&g.coupling, l->x_f_m, l->v_f_m_s, g.x_g_m, g.v_g_m_s);
    }
    float f_motor_n = f_n;
    if (l->p.force_sensor_fitted) {
        /* close the loop on the measured finger force, so the non-back-drivable gearbox follows
         * the finger: with F = 0 the motor moves until the finger feels nothing */
        f_motor_n = clampf(f_n + l->p.force_loop_gain * (f_n - out->force_meas_n), -g.coupling.f_max_n,
                           g.coupling.f_max_n);
    }
    const float i_want_a = f_motor_n / l->p.force_n_per_a;
    const float i_a = clampf(i_want_a, -l->p.current_max_a, l->p.current_max_a);
    out->force_limited = f_n >= g.coupling.f_max_n || f_n <= -g.coupling.f_max_n;
    out->current_limited = i_a != i_want_a;
    out->force_cmd_n = f_n;
    out->current_cmd_a = i_a;
    out->duty = clampf(i_a * l->p.winding_ohm / l->p.supply_v, -1.0f, 1.0f);
    out->motor_enable = true;
}
