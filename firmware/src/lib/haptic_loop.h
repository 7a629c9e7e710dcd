/* The pinch device's 1 kHz loop: encoder -> finger opening x_f and its rate v_f; set-points ->
 * gripper x_g, v_g at this instant; the virtual coupling force; then force and current limits,
 * the motor command, and the guards (set-point watchdog, clutch, over-current). Model (params) and
 * state apart: the params never change in the loop. */
#ifndef HAPSUIT_HAPTIC_LOOP_H
#define HAPSUIT_HAPTIC_LOOP_H

#include <stdbool.h>
#include <stdint.h>

#include "haptic_coupling.h"
#include "haptic_setpoint.h"

typedef struct {
    /* kinematics: x_f = x_f_at_zero_m + counts / counts_per_m (encoder x4, through gearbox and
     * linkage to the index-thumb distance) */
    float counts_per_m;
    float x_f_at_zero_m;
    float velocity_cutoff_hz; /* 0: v_f by backward difference (spec/haptics.md, the form the
                               * passivity condition assumes); > 0: low-passed at this cutoff */
    /* passivity (spec/haptics.md): set-points whose gains break b > K_h T / 2 + |B_h| are refused */
    float device_damping_n_s_per_m; /* b, the device's own damping at the finger */
    float period_s;                 /* T, the loop period */
    /* motor and driver: finger force per motor current (torque constant x gear ratio / lever arm) */
    float force_n_per_a;
    float current_max_a;     /* commanded current limit */
    float winding_ohm;       /* duty = i * R / V: voltage-mode driver, back-EMF neglected */
    float supply_v;
    float current_trip_a;    /* measured current above this: motor off (fault) */
    float current_a_per_count;
    uint16_t current_zero_count;
    /* force sensor, where fitted: the 300:1 gearbox barely back-drives, so without the sensor the
     * finger's push does not reach the encoder until the motor moves */
    bool force_sensor_fitted;
    float force_n_per_count;
    uint16_t force_zero_count;
    float force_loop_gain;   /* command = F + gain * (F - F_measured) */
    /* timing */
    uint32_t render_delay_us;     /* render set-points this far in the past (0: at once) */
    uint32_t extrapolate_max_us;  /* past the newest set-point, follow its rate this long */
    uint32_t watchdog_timeout_us; /* no set-point for this long: motor off */
    uint32_t clutch_debounce_us;
    uint32_t fault_hold_us;       /* an over-current trip keeps the motor off this long */
} haptic_params_t;

/* Values for the reference pinch device (README: haptic board). */
extern const haptic_params_t HAPTIC_PARAMS_DEFAULT;

typedef enum {
    HAPTIC_IDLE = 0,     /* no set-point yet, or the host asks for free fingers: motor off */
    HAPTIC_RUNNING,      /* coupling rendered */
    HAPTIC_WATCHDOG,     /* set-points stopped: motor off */
    HAPTIC_CLUTCH,       /* clutch held: decoupled, motor off */
    HAPTIC_OVERCURRENT,  /* measured current tripped: motor off for fault_hold_us */
} haptic_mode_t;

typedef struct {
    uint64_t now_us;
    int32_t encoder_counts; /* extended to 32 bits (encoder_extend) */
    uint16_t force_adc;
    uint16_t current_adc;
    bool clutch_pressed; /* raw, undebounced level */
} haptic_inputs_t;

typedef struct {
    haptic_mode_t mode;
    bool motor_enable;
    float duty;         /* [-1, 1], sign = direction */
    float force_cmd_n;  /* coupling force after the limits (0 when the motor is off) */
    float force_meas_n; /* 0 without a sensor */
    float current_cmd_a;
    float current_meas_a;
    bool force_limited;   /* the coupling force hit f_max */
    bool current_limited; /* the current command hit current_max_a */
    float x_f_m, v_f_m_s, x_g_m, v_g_m_s;
    bool clutch; /* debounced */
} haptic_outputs_t;

typedef struct {
    haptic_params_t p;
    setpoint_queue_t setpoints;
    uint64_t last_setpoint_arrival_us;
    bool have_setpoint;
    bool have_position;
    uint64_t last_step_us;
    float x_f_m;
    float v_f_m_s;
    bool clutch_stable;
    bool clutch_raw_last;
    uint64_t clutch_change_us;
    uint64_t fault_until_us;
    bool fault_active;
    haptic_mode_t last_mode;
    uint32_t watchdog_trips;
    uint32_t overcurrent_trips;
    uint32_t refused_not_passive;
    float passivity_energy_j; /* the passivity controller's observed energy on push forces [J] */
    haptic_push_entry_t push_entry; /* a push's start at the finger */
} haptic_loop_t;

void haptic_loop_init(haptic_loop_t *l, const haptic_params_t *p);
/* Colgate and Schenkel (1997), as the host checks it: b > K_h T / 2 + |B_h|. */
bool haptic_gains_passive(const haptic_params_t *p, const haptic_coupling_t *c);
/* A set-point received at arrival_us (board clock). False, and counted, when refused: not newer
 * than the last one, or its gains are not passive on this device. */
bool haptic_loop_on_setpoint(haptic_loop_t *l, const haptic_setpoint_t *sp, uint64_t arrival_us);
void haptic_loop_step(haptic_loop_t *l, const haptic_inputs_t *in, haptic_outputs_t *out);

/* 16-bit hardware counter -> running 32-bit count (called faster than 32768 counts per call). */
int32_t encoder_extend(int32_t *count, uint16_t *last16, uint16_t now16);

#endif
