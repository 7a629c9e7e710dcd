/* The coupling law (own known answers, then the shared vectors), set-point interpolation and the
 * 1 kHz loop's guards. */
#include <math.h>

#include "haptic_coupling.h"
#include "haptic_loop.h"
#include "haptic_setpoint.h"
#include "haptic_vectors.h"
#include "test_common.h"

static const haptic_coupling_t K200 = {200.0f, 2.0f, 5.0f, 1.0f};

static void coupling_known_answers(void **state)
{
    (void)state;
    /* fingers 10 mm wider than the gripper, closing-apart at 0.1 m/s: -200*0.01 - 2*0.1 = -2.2 N */
    assert_float_equal(haptic_coupling_force_n(&K200, 0.05f, 0.1f, 0.04f, 0.0f), -2.2f, 1e-5f);
    /* only the relative velocity counts */
    assert_float_equal(haptic_coupling_force_n(&K200, 0.05f, 0.3f, 0.04f, 0.2f), -2.2f, 1e-5f);
    /* squeezing 50 mm into a closed gripper asks 10 N: limited to f_max */
    assert_float_equal(haptic_coupling_force_n(&K200, 0.0f, 0.0f, 0.05f, 0.0f), 5.0f, 0.0f);
    assert_float_equal(haptic_coupling_force_n(&K200, 0.10f, 0.0f, 0.05f, 0.0f), -5.0f, 0.0f);
    haptic_coupling_t half = K200;
    half.gain_scale = 0.5f;
    assert_float_equal(haptic_coupling_force_n(&half, 0.05f, 0.1f, 0.04f, 0.0f), -1.1f, 1e-5f);
    half.gain_scale = 0.0f;
    assert_float_equal(haptic_coupling_force_n(&half, 0.0f, 0.0f, 0.05f, 0.0f), 0.0f, 0.0f);
}

/* Tolerance against the Rust core's double-precision answers: single precision on the M4F,
 * |dF| <= 1e-4 N + 1e-5 |F|. */
static void coupling_matches_shared_vectors(void **state)
{
    (void)state;
#if HAPTIC_VECTOR_COUNT == 0
    SKIP_TEST("skipped: spec/vectors/haptic_coupling.json is not on this branch yet\n");
#else
    double worst = 0.0;
    for (size_t i = 0; i < HAPTIC_VECTOR_COUNT; i++) {
        const double *v = HAPTIC_VECTORS[i];
        const haptic_coupling_t c = {(float)v[0], (float)v[1], (float)v[2], (float)v[3]};
        const float f = haptic_coupling_force_n(&c, (float)v[4], (float)v[5], (float)v[6], (float)v[7]);
        const double tol = 1e-4 + 1e-5 * fabs(v[8]);
        worst = fmax(worst, fabs((double)f - v[8]));
        if (fabs((double)f - v[8]) > tol) {
            fail_msg("%s case %zu: firmware %.7g N, vector %.7g N", HAPTIC_VECTOR_SOURCE, i, (double)f, v[8]);
        }
        /* the one-sided law of push mode */
        const float push = haptic_push_force_n(&c, (float)v[4], (float)v[5], (float)v[6], (float)v[7]);
        if (fabs((double)push - v[9]) > 1e-4 + 1e-5 * fabs(v[9])) {
            fail_msg("%s case %zu: firmware push %.7g N, vector %.7g N", HAPTIC_VECTOR_SOURCE, i, (double)push, v[9]);
        }
    }
    print_message("%d vectors from %s within 1e-4 N + 1e-5 |F| (worst %.2g N)\n", HAPTIC_VECTOR_COUNT,
                  HAPTIC_VECTOR_SOURCE, worst);
#endif
}

static haptic_setpoint_t sp(uint64_t t_us, float x, float v)
{
    haptic_setpoint_t s = {t_us, x, v, K200, true, false};
    return s;
}

static void setpoints_interpolate_between_timestamps(void **state)
{
    (void)state;
    setpoint_queue_t q;
    haptic_setpoint_t out;
    setpoint_queue_init(&q);
    assert_false(setpoint_queue_sample(&q, 0u, 20000u, &out));
    haptic_setpoint_t a = sp(1000u, 0.02f, 0.1f);
    haptic_setpoint_t b = sp(11000u, 0.04f, 0.3f);
    assert_true(setpoint_queue_push(&q, &a));
    assert_true(setpoint_queue_push(&q, &b));
    assert_true(setpoint_queue_sample(&q, 3500u, 20000u, &out)); /* a quarter of the way */
    assert_float_equal(out.x_g_m, 0.025f, 1e-6f);
    assert_float_equal(out.v_g_m_s, 0.15f, 1e-6f);
    assert_true(setpoint_queue_sample(&q, 500u, 20000u, &out)); /* before the first: the first */
    assert_float_equal(out.x_g_m, 0.02f, 0.0f);
}

static void past_the_newest_follows_its_rate_then_holds(void **state)
{
    (void)state;
    setpoint_queue_t q;
    haptic_setpoint_t out;
    setpoint_queue_init(&q);
    haptic_setpoint_t b = sp(11000u, 0.04f, 0.3f);
    assert_true(setpoint_queue_push(&q, &b));
    assert_true(setpoint_queue_sample(&q, 20000u, 20000u, &out)); /* 9 ms ahead */
    assert_float_equal(out.x_g_m, 0.04f + 0.3f * 0.009f, 1e-6f);
    assert_float_equal(out.v_g_m_s, 0.3f, 0.0f);
    assert_true(setpoint_queue_sample(&q, 40000u, 20000u, &out)); /* 29 ms: held at 20 ms */
    assert_float_equal(out.x_g_m, 0.04f + 0.3f * 0.020f, 1e-6f);
    assert_float_equal(out.v_g_m_s, 0.0f, 0.0f);
}

static void setpoints_out_of_order_are_rejected(void **state)
{
    (void)state;
    setpoint_queue_t q;
    haptic_setpoint_t out;
    setpoint_queue_init(&q);
    haptic_setpoint_t a = sp(5000u, 0.01f, 0.0f);
    haptic_setpoint_t b = sp(4000u, 0.09f, 0.0f);
    assert_true(setpoint_queue_push(&q, &a));
    assert_false(setpoint_queue_push(&q, &b));
    assert_false(setpoint_queue_push(&q, &a)); /* a duplicate too */
    assert_int_equal(q.rejected_out_of_order, 2);
    assert_true(setpoint_queue_sample(&q, 9000u, 0u, &out));
    assert_float_equal(out.x_g_m, 0.01f, 0.0f);
}

static void setpoint_ring_keeps_the_newest(void **state)
{
    (void)state;
    setpoint_queue_t q;
    haptic_setpoint_t out;
    setpoint_queue_init(&q);
    for (uint64_t i = 0; i < 20u; i++) {
        haptic_setpoint_t s = sp(1000u * i, (float)i, 0.0f);
        assert_true(setpoint_queue_push(&q, &s));
    }
    assert_int_equal(q.count, SETPOINT_QUEUE_LEN);
    assert_true(setpoint_queue_sample(&q, 15500u, 0u, &out));
    assert_float_equal(out.x_g_m, 15.5f, 1e-5f);
    assert_true(setpoint_queue_sample(&q, 0u, 0u, &out)); /* oldest kept is #12 */
    assert_float_equal(out.x_g_m, 12.0f, 0.0f);
}

static void encoder_count_extends_through_wrap(void **state)
{
    (void)state;
    int32_t count = 0;
    uint16_t last = 65530u;
    assert_int_equal(encoder_extend(&count, &last, 65535u), 5);
    assert_int_equal(encoder_extend(&count, &last, 10u), 16); /* wrapped upwards */
    assert_int_equal(encoder_extend(&count, &last, 65526u), -4); /* and back down */
}

/* ---- the loop ---- */

typedef struct {
    haptic_loop_t loop;
    haptic_inputs_t in;
    haptic_outputs_t out;
} rig_t;

static void rig_init(rig_t *r, const haptic_params_t *p)
{
    haptic_loop_init(&r->loop, p);
    r->in = (haptic_inputs_t){0};
    r->in.now_us = 100000u;
    r->in.force_adc = p->force_zero_count;
    r->in.current_adc = p->current_zero_count;
}

/* Runs the loop at 1 kHz for ms milliseconds with the finger at x_f_m, set-points every 10 ms
 * when send is true (gripper at x_g_m). */
static bool g_couple = true;
static bool g_push = false;

static void rig_run(rig_t *r, uint32_t ms, float x_f_m, float x_g_m, bool send)
{
    for (uint32_t i = 0; i < ms; i++) {
        r->in.now_us += 1000u;
        if (send && r->in.now_us % 10000u == 0u) {
            haptic_setpoint_t s = sp(r->in.now_us, x_g_m, 0.0f);
            s.couple = g_couple;
            s.push = g_push;
            haptic_loop_on_setpoint(&r->loop, &s, r->in.now_us);
        }
        r->in.encoder_counts = (int32_t)lroundf((x_f_m - r->loop.p.x_f_at_zero_m) * r->loop.p.counts_per_m);
        haptic_loop_step(&r->loop, &r->in, &r->out);
    }
}

static void idle_until_setpoints_arrive(void **state)
{
    (void)state;
    rig_t r;
    rig_init(&r, &HAPTIC_PARAMS_DEFAULT);
    rig_run(&r, 50u, 0.03f, 0.0f, false);
    assert_int_equal(r.out.mode, HAPTIC_IDLE);
    assert_false(r.out.motor_enable);
    assert_float_equal(r.out.duty, 0.0f, 0.0f);
}

static void renders_the_coupling_force(void **state)
{
    (void)state;
    rig_t r;
    rig_init(&r, &HAPTIC_PARAMS_DEFAULT);
    rig_run(&r, 100u, 0.030f, 0.035f, true); /* fingers 5 mm closer than the gripper */
    assert_int_equal(r.out.mode, HAPTIC_RUNNING);
    assert_true(r.out.motor_enable);
    const haptic_params_t *p = &HAPTIC_PARAMS_DEFAULT;
    const float count_m = 1.0f / p->counts_per_m; /* the encoder's resolution */
    assert_float_equal(r.out.x_f_m, 0.030f, 0.5f * count_m);
    assert_float_equal(r.out.x_g_m, 0.035f, 1e-6f);
    assert_float_equal(r.out.v_f_m_s, 0.0f, 1e-6f);
    /* -200 * (x_f - 0.035): 1 N within the encoder's half count */
    assert_float_equal(r.out.force_cmd_n, -200.0f * (r.out.x_f_m - 0.035f), 1e-4f);
    assert_float_equal(r.out.force_cmd_n, 1.0f, 200.0f * 0.5f * count_m + 1e-4f);
    assert_float_equal(r.out.current_cmd_a, r.out.force_cmd_n / p->force_n_per_a, 1e-6f);
    assert_float_equal(r.out.duty, r.out.current_cmd_a * p->winding_ohm / p->supply_v, 1e-6f);
    assert_true(r.out.duty > 0.0f); /* pushing apart */
    assert_false(r.out.force_limited);
    assert_false(r.out.current_limited);
}

static void free_mode_turns_the_motor_off(void **state)
{
    (void)state;
    rig_t r;
    rig_init(&r, &HAPTIC_PARAMS_DEFAULT);
    g_couple = false;
    rig_run(&r, 100u, 0.030f, 0.035f, true);
    g_couple = true;
    assert_int_equal(r.out.mode, HAPTIC_IDLE);
    assert_false(r.out.motor_enable);
    rig_run(&r, 20u, 0.030f, 0.035f, true);
    assert_int_equal(r.out.mode, HAPTIC_RUNNING);
}

static void current_limit_caps_the_command(void **state)
{
    (void)state;
    haptic_params_t p = HAPTIC_PARAMS_DEFAULT;
    p.force_n_per_a = 2.0f; /* a weak motor: 5 N would need 2.5 A */
    rig_t r;
    rig_init(&r, &p);
    rig_run(&r, 100u, 0.0f, 0.05f, true);
    assert_float_equal(r.out.force_cmd_n, 5.0f, 0.0f); /* force limit */
    assert_float_equal(r.out.current_cmd_a, p.current_max_a, 0.0f);
    assert_true(r.out.force_limited);
    assert_true(r.out.current_limited);
}

static void watchdog_stops_the_motor_and_recovers(void **state)
{
    (void)state;
    rig_t r;
    rig_init(&r, &HAPTIC_PARAMS_DEFAULT);
    rig_run(&r, 100u, 0.030f, 0.035f, true);
    assert_true(r.out.motor_enable);
    rig_run(&r, 100u, 0.030f, 0.035f, false); /* exactly the timeout: still running */
    assert_int_equal(r.out.mode, HAPTIC_RUNNING);
    rig_run(&r, 1u, 0.030f, 0.035f, false);
    assert_int_equal(r.out.mode, HAPTIC_WATCHDOG);
    assert_false(r.out.motor_enable);
    assert_float_equal(r.out.duty, 0.0f, 0.0f);
    assert_int_equal(r.loop.watchdog_trips, 1);
    rig_run(&r, 20u, 0.030f, 0.035f, true);
    assert_int_equal(r.out.mode, HAPTIC_RUNNING);
}

static void clutch_is_debounced_and_decouples(void **state)
{
    (void)state;
    rig_t r;
    rig_init(&r, &HAPTIC_PARAMS_DEFAULT);
    rig_run(&r, 100u, 0.030f, 0.035f, true);
    r.in.clutch_pressed = true;
    rig_run(&r, 3u, 0.030f, 0.035f, true); /* a 3 ms bounce */
    r.in.clutch_pressed = false;
    rig_run(&r, 1u, 0.030f, 0.035f, true);
    assert_false(r.out.clutch);
    assert_int_equal(r.out.mode, HAPTIC_RUNNING);
    r.in.clutch_pressed = true;
    rig_run(&r, 6u, 0.030f, 0.035f, true);
    assert_true(r.out.clutch);
    assert_int_equal(r.out.mode, HAPTIC_CLUTCH);
    assert_false(r.out.motor_enable);
}

static void overcurrent_trips_and_holds(void **state)
{
    (void)state;
    const haptic_params_t *p = &HAPTIC_PARAMS_DEFAULT;
    rig_t r;
    rig_init(&r, p);
    rig_run(&r, 100u, 0.030f, 0.035f, true);
    r.in.current_adc = (uint16_t)(p->current_zero_count + 1.5f * p->current_trip_a / p->current_a_per_count);
    rig_run(&r, 1u, 0.030f, 0.035f, true);
    assert_int_equal(r.out.mode, HAPTIC_OVERCURRENT);
    assert_false(r.out.motor_enable);
    r.in.current_adc = p->current_zero_count;
    rig_run(&r, p->fault_hold_us / 1000u - 1u, 0.030f, 0.035f, true);
    assert_int_equal(r.out.mode, HAPTIC_OVERCURRENT);
    rig_run(&r, 2u, 0.030f, 0.035f, true);
    assert_int_equal(r.out.mode, HAPTIC_RUNNING);
    assert_int_equal(r.loop.overcurrent_trips, 1);
}

static void velocity_follows_a_steady_motion(void **state)
{
    (void)state;
    rig_t r;
    rig_init(&r, &HAPTIC_PARAMS_DEFAULT);
    /* two encoder counts per millisecond (~70 mm/s), so that the backward difference is exact */
    const float v = 2.0f * 1000.0f / HAPTIC_PARAMS_DEFAULT.counts_per_m;
    float x = 0.02f;
    for (int i = 0; i < 200; i++) {
        x += v * 0.001f;
        rig_run(&r, 1u, x, 0.035f, true);
    }
    assert_float_equal(r.out.v_f_m_s, v, 0.001f); /* backward difference */
    haptic_params_t p = HAPTIC_PARAMS_DEFAULT;
    p.velocity_cutoff_hz = 50.0f; /* the low-passed estimate: a step in speed shows after ~3 ms */
    rig_init(&r, &p);
    rig_run(&r, 10u, 0.02f, 0.035f, true);
    x = 0.02f;
    x += v * 0.001f;
    rig_run(&r, 1u, x, 0.035f, true);
    assert_true(r.out.v_f_m_s > 0.1f * v && r.out.v_f_m_s < 0.4f * v);
    for (int i = 0; i < 100; i++) {
        x += v * 0.001f;
        rig_run(&r, 1u, x, 0.035f, true);
    }
    assert_float_equal(r.out.v_f_m_s, v, 0.001f);
}

static void non_passive_gains_are_refused(void **state)
{
    (void)state;
    const haptic_params_t *p = &HAPTIC_PARAMS_DEFAULT; /* b = 5 N*s/m, T = 1 ms */
    const haptic_coupling_t ok = {4000.0f, 2.5f, 5.0f, 1.0f}; /* 2 + 2.5 < 5 */
    const haptic_coupling_t stiff = {6000.0f, 2.5f, 5.0f, 1.0f}; /* 3 + 2.5 > 5 */
    const haptic_coupling_t damped = {0.0f, -5.0f, 5.0f, 1.0f}; /* |B_h| counts */
    assert_true(haptic_gains_passive(p, &ok));
    assert_false(haptic_gains_passive(p, &stiff));
    assert_false(haptic_gains_passive(p, &damped));
    haptic_loop_t l;
    haptic_loop_init(&l, p);
    haptic_setpoint_t s = {1000u, 0.03f, 0.0f, stiff, true, false};
    assert_false(haptic_loop_on_setpoint(&l, &s, 1000u));
    assert_int_equal(l.refused_not_passive, 1);
    assert_false(l.have_setpoint);
    s.couple = false; /* free fingers: the gains do not act */
    assert_true(haptic_loop_on_setpoint(&l, &s, 1000u));
    s = (haptic_setpoint_t){2000u, 0.03f, 0.0f, ok, true, false};
    assert_true(haptic_loop_on_setpoint(&l, &s, 2000u));
}

/* Push mode: the one-sided law, through the passivity controller. */
static void push_mode_only_pushes_and_gives_no_energy(void **state)
{
    (void)state;
    const haptic_coupling_t c = {3000.0f, 1.0f, 20.0f, 1.0f};
    assert_float_equal(haptic_push_force_n(&c, 0.049f, 0.0f, 0.050f, 0.0f), 3.0f, 1e-4f);
    assert_float_equal(haptic_push_force_n(&c, 0.051f, 0.0f, 0.050f, 0.0f), 0.0f, 0.0f);
    float e = 0.0f;
    /* the finger pressing in against 5 N: its own work, the force unchanged */
    assert_float_equal(haptic_passivity_step(&e, 5.0f, -0.1f, 0.001f), 5.0f, 0.0f);
    assert_float_equal(e, -5e-4f, 1e-9f);
    /* pushed out at 0.2 m/s by 10 N: past the 5e-4 J it put in, the push is damped to 2.5 N */
    assert_float_equal(haptic_passivity_step(&e, 10.0f, 0.2f, 0.001f), 2.5f, 1e-4f);
    assert_float_equal(e, 0.0f, 1e-9f);
}

/* A push starts at the finger and follows it out to the set-point's wall (hapsuit_core's
 * PushEntry test, the same cases). */
static void push_starts_at_the_finger_and_follows_it_out(void **state)
{
    (void)state;
    haptic_push_entry_t e = {0};
    assert_float_equal(haptic_push_wall_m(&e, 0.06f, 0.04f), 0.04f, 1e-7f);  /* rendered at the finger */
    assert_float_equal(haptic_push_wall_m(&e, 0.06f, 0.039f), 0.04f, 1e-7f); /* pressed in: it stays */
    assert_float_equal(haptic_push_wall_m(&e, 0.06f, 0.05f), 0.05f, 1e-7f);  /* opened: it follows */
    assert_float_equal(haptic_push_wall_m(&e, 0.06f, 0.065f), 0.06f, 1e-7f); /* no further than the wall */
    assert_float_equal(haptic_push_wall_m(&e, 0.06f, 0.05f), 0.06f, 1e-7f);  /* then stays there */
    e = (haptic_push_entry_t){0};
    assert_float_equal(haptic_push_wall_m(&e, 0.06f, 0.07f), 0.06f, 1e-7f); /* a finger outside */
}

/* The loop in push mode: a wall that arrives 5 mm inside the finger is rendered at the finger
 * (no push), pressing 1 mm further in pushes K_h * 1 mm, and a free set-point starts it afresh. */
static void push_mode_starts_the_wall_at_the_finger(void **state)
{
    (void)state;
    rig_t r;
    rig_init(&r, &HAPTIC_PARAMS_DEFAULT);
    g_push = true;
    rig_run(&r, 100u, 0.030f, 0.035f, true);
    assert_int_equal(r.out.mode, HAPTIC_RUNNING);
    assert_float_equal(r.out.force_cmd_n, 0.0f, 1e-4f);
    rig_run(&r, 100u, 0.029f, 0.035f, true);
    const float k = K200.k_h_n_per_m;
    const float count_m = 1.0f / HAPTIC_PARAMS_DEFAULT.counts_per_m;
    const float wall_m = 0.035f - r.loop.push_entry.offset_m; /* where the finger was, 3 cm */
    assert_float_equal(wall_m, 0.030f, count_m);
    assert_float_equal(r.out.force_cmd_n, k * (wall_m - r.out.x_f_m), 1e-4f);
    assert_true(r.out.force_cmd_n > 0.5f * k * 0.001f);
    /* free set-points, then a push again: started afresh at the finger */
    g_push = false;
    g_couple = false;
    rig_run(&r, 30u, 0.029f, 0.035f, true);
    g_couple = true;
    g_push = true;
    rig_run(&r, 100u, 0.029f, 0.035f, true);
    assert_float_equal(r.out.force_cmd_n, 0.0f, 1e-4f);
    g_push = false;
}

static void force_sensor_closes_the_loop(void **state)
{
    (void)state;
    haptic_params_t p = HAPTIC_PARAMS_DEFAULT;
    p.force_sensor_fitted = true;
    rig_t r;
    rig_init(&r, &p);
    /* coupling asks 1 N; the sensor reads 0.5 N: command 1 + 2 * (1 - 0.5) = 2 N */
    r.in.force_adc = (uint16_t)(p.force_zero_count + lroundf(0.5f / p.force_n_per_count));
    rig_run(&r, 100u, 0.030f, 0.035f, true);
    assert_float_equal(r.out.force_meas_n, 0.5f, p.force_n_per_count);
    assert_float_equal(r.out.current_cmd_a * p.force_n_per_a, 2.0f, 0.02f);
    /* the coupling asks nothing and the finger pushes 1 N: the motor yields (negative command) */
    r.in.force_adc = (uint16_t)(p.force_zero_count + lroundf(1.0f / p.force_n_per_count));
    rig_run(&r, 100u, 0.035f, 0.035f, true);
    assert_true(r.out.current_cmd_a < 0.0f);
}

static const struct CMUnitTest tests[] = {
    cmocka_unit_test(coupling_known_answers),
    cmocka_unit_test(coupling_matches_shared_vectors),
    cmocka_unit_test(setpoints_interpolate_between_timestamps),
    cmocka_unit_test(past_the_newest_follows_its_rate_then_holds),
    cmocka_unit_test(setpoints_out_of_order_are_rejected),
    cmocka_unit_test(setpoint_ring_keeps_the_newest),
    cmocka_unit_test(encoder_count_extends_through_wrap),
    cmocka_unit_test(idle_until_setpoints_arrive),
    cmocka_unit_test(renders_the_coupling_force),
    cmocka_unit_test(free_mode_turns_the_motor_off),
    cmocka_unit_test(current_limit_caps_the_command),
    cmocka_unit_test(watchdog_stops_the_motor_and_recovers),
    cmocka_unit_test(clutch_is_debounced_and_decouples),
    cmocka_unit_test(overcurrent_trips_and_holds),
    cmocka_unit_test(velocity_follows_a_steady_motion),
    cmocka_unit_test(force_sensor_closes_the_loop),
    cmocka_unit_test(push_mode_only_pushes_and_gives_no_energy),
        cmocka_unit_test(push_starts_at_the_finger_and_follows_it_out),
        cmocka_unit_test(push_mode_starts_the_wall_at_the_finger),
    cmocka_unit_test(non_passive_gains_are_refused),
};

DEFINE_GROUP(run_haptic_tests, "haptic", tests)
