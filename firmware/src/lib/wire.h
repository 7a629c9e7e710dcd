/* The wire protocol between a board and the host (spec/protocol.md): a 24-byte header, the
 * payload of its kind, a 16-byte keyed BLAKE2s tag. All integers little-endian, floats IEEE-754
 * binary32. The Rust codec (crates/hapsuit-proto) is the other implementation; both pass the
 * vectors in spec/vectors/protocol/. The board encodes every kind and decodes every kind, so the
 * host tests can check both directions byte for byte. */
#ifndef HAPSUIT_WIRE_H
#define HAPSUIT_WIRE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define WIRE_VERSION 1u
#define WIRE_HEADER_LEN 24u
#define WIRE_TAG_LEN 16u
#define WIRE_KEY_LEN 32u
#define WIRE_MAX_WINDOW 8u
#define WIRE_IMU_SETTINGS_LEN 7u
#define WIRE_IMU_SAMPLE_LEN 29u
#define WIRE_HAPTIC_HEAD_LEN 8u
#define WIRE_HAPTIC_SAMPLE_LEN 23u
/* The longest packet: an IMU packet with 8 samples. */
#define WIRE_MAX_PACKET_LEN (WIRE_HEADER_LEN + WIRE_IMU_SETTINGS_LEN + WIRE_MAX_WINDOW * WIRE_IMU_SAMPLE_LEN + WIRE_TAG_LEN)

typedef enum {
    WIRE_HELLO = 0x01,
    WIRE_HEARTBEAT = 0x02,
    WIRE_PONG = 0x03,
    WIRE_IMU = 0x10,
    WIRE_HAPTIC = 0x11,
    WIRE_WELCOME = 0x81,
    WIRE_PING = 0x82,
    WIRE_SETPOINT = 0x83,
    WIRE_CONFIG = 0x84,
    WIRE_PROMPT = 0x85,
} wire_kind_t;

/* Hello capability bits */
#define WIRE_CAP_IMU 0x01u
#define WIRE_CAP_HAPTIC 0x02u
#define WIRE_CAP_FORCE_SENSOR 0x04u
#define WIRE_CAP_CLUTCH_INPUT 0x08u
#define WIRE_CAP_BATTERY_SENSE 0x10u
#define WIRE_CAP_PROMPT 0x20u
/* Heartbeat bits */
#define WIRE_INPUT_CLUTCH 0x01u
#define WIRE_STATUS_IMU_FAULT 0x01u
#define WIRE_STATUS_MAG_FAULT 0x02u
#define WIRE_STATUS_HAPTIC_FAULT 0x04u
#define WIRE_STATUS_LOW_BATTERY 0x08u
/* IMU sample flags */
#define WIRE_IMU_MAG_FRESH 0x01u
#define WIRE_IMU_MAG_OVERFLOW 0x02u
/* Haptic sample flags */
#define WIRE_HAPTIC_FORCE_SENSOR 0x01u
#define WIRE_HAPTIC_CURRENT_LIMITED 0x02u
#define WIRE_HAPTIC_FORCE_LIMITED 0x04u
/* Haptic loop states */
#define WIRE_LOOP_IDLE 0u
#define WIRE_LOOP_COUPLING 1u
#define WIRE_LOOP_WATCHDOG 2u
#define WIRE_LOOP_FAULT 3u

typedef struct {
    uint8_t board_id;
    uint32_t session; /* 0 in a Hello */
    uint32_t seq;     /* the sender's packet counter, from 1 after boot */
    uint64_t t_us;    /* the sender's clock when sent */
} wire_header_t;

typedef struct {
    uint64_t board_nonce;
    uint8_t fw_major, fw_minor;
    uint16_t fw_patch;
    uint32_t capabilities;
} wire_hello_t;

typedef struct {
    uint64_t board_nonce;
    uint16_t heartbeat_interval_ms;
    uint16_t link_timeout_ms;
} wire_welcome_t;

typedef struct {
    uint16_t battery_mv;
    uint8_t inputs;
    uint8_t status;
    uint16_t rx_ok;
    uint16_t rx_rejected;
    uint32_t config_seq;
} wire_heartbeat_t;

typedef struct {
    uint32_t ping_id;
} wire_ping_t;

typedef struct {
    uint32_t ping_id;
    uint64_t t_host_ping_us;
    uint64_t t_board_rx_us;
} wire_pong_t;

typedef struct {
    uint8_t gyro_range;     /* GYRO_FS_SEL code 0..3 (250, 500, 1000, 2000 deg/s) */
    uint8_t accel_range;    /* ACCEL_FS_SEL code 0..3 (2, 4, 8, 16 g) */
    uint8_t mag_resolution; /* 0: 14 bit (0.6 uT/LSB), 1: 16 bit (0.15 uT/LSB) */
    uint8_t asa[3];         /* AK8963 fuse-ROM ASAX, ASAY, ASAZ */
} wire_imu_settings_t;

typedef struct {
    uint64_t t_us;
    int16_t gyr[3], acc[3], mag[3]; /* raw counts; mag in AK8963 axes */
    int16_t temp;
    uint8_t flags;
} wire_imu_sample_t;

typedef struct {
    wire_imu_settings_t settings;
    uint8_t count; /* 1..8, oldest first */
    wire_imu_sample_t samples[WIRE_MAX_WINDOW];
} wire_imu_t;

typedef struct {
    uint64_t t_us;
    int32_t encoder_counts;
    int32_t x_f_um;
    int16_t motor_current_ma;
    int16_t force_cmd_mn;
    uint16_t force_raw;
    uint8_t flags;
} wire_haptic_sample_t;

typedef struct {
    uint16_t loop_rate_hz;
    uint8_t loop_state;
    uint8_t count;
    uint32_t setpoint_seq;
    wire_haptic_sample_t samples[WIRE_MAX_WINDOW];
} wire_haptic_t;

typedef struct {
    uint64_t t_board_us;
    int32_t x_g_um;
    int32_t v_g_um_s;
    float stiffness_n_per_m;
    float damping_n_s_per_m;
    float force_max_n;
    uint8_t mode; /* 0 free, 1 couple, 2 push (one-sided) */
} wire_setpoint_t;

typedef struct {
    uint16_t imu_rate_hz;
    uint8_t gyro_range, accel_range, mag_resolution;
    uint8_t dlpf_cfg;
    uint8_t window;
    uint16_t haptic_report_hz;
    uint16_t heartbeat_interval_ms;
} wire_config_t;

/* What the host asks of the operator (spec/protocol.md, "Prompt"): sent only to boards announcing
 * WIRE_CAP_PROMPT; this firmware decodes it (so it is never counted rejected) but shows nothing. */
typedef struct {
    uint8_t step; /* 0 idle .. 7 wait */
    uint8_t attempt;
    uint8_t sides; /* bit 0 left, bit 1 right */
} wire_prompt_t;

typedef struct {
    wire_kind_t kind;
    wire_header_t header;
    union {
        wire_hello_t hello;
        wire_welcome_t welcome;
        wire_heartbeat_t heartbeat;
        wire_ping_t ping;
        wire_pong_t pong;
        wire_imu_t imu;
        wire_haptic_t haptic;
        wire_setpoint_t setpoint;
        wire_config_t config;
        wire_prompt_t prompt;
    } u;
} wire_packet_t;

/* Why a packet was refused: the receiver's counters of spec/protocol.md, "Errors". */
typedef enum {
    WIRE_OK = 0,
    WIRE_TRUNCATED,
    WIRE_BAD_LENGTH,
    WIRE_BAD_FORMAT,
    WIRE_UNKNOWN_VERSION,
    WIRE_BAD_MAC,
    WIRE_REPLAYED,
    WIRE_WRONG_SESSION,
    WIRE_BUFFER_TOO_SMALL, /* encoding only */
} wire_error_t;

typedef struct {
    wire_error_t error;
    const char *field;    /* for WIRE_BAD_FORMAT: which field (or "magic", "kind", ...) */
    const char *expected; /* and what it must be */
} wire_status_t;

const char *wire_error_name(wire_error_t e);

/* Encodes p tagged under key into out (cap bytes). Returns the length, 0 on error (*st says why;
 * a packet decode would refuse is not written). */
size_t wire_encode(const wire_packet_t *p, const uint8_t key[WIRE_KEY_LEN], uint8_t *out, size_t cap,
                   wire_status_t *st);
/* Checks and reads one datagram, in the order of spec/protocol.md: length, magic, version,
 * payload_len, tag, then fields. *out is zeroed first. */
wire_status_t wire_decode(const uint8_t *bytes, size_t len, const uint8_t key[WIRE_KEY_LEN], wire_packet_t *out);

#endif
