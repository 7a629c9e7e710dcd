#include "wire.h"

#include <math.h>
#include <string.h>

#include "mac.h"

static const uint8_t MAGIC[2] = {'H', 'S'};

const char *wire_error_name(wire_error_t e)
{
    switch (e) {
    case WIRE_OK:
        return "ok";
    case WIRE_TRUNCATED:
        return "truncated";
    case WIRE_BAD_LENGTH:
        return "bad_length";
    case WIRE_BAD_FORMAT:
        return "bad_format";
    case WIRE_UNKNOWN_VERSION:
        return "unknown_version";
    case WIRE_BAD_MAC:
        return "bad_mac";
    case WIRE_REPLAYED:
        return "replayed";
    case WIRE_WRONG_SESSION:
        return "wrong_session";
    case WIRE_BUFFER_TOO_SMALL:
        return "buffer_too_small";
    }
    return "unknown";
}

static wire_status_t status(wire_error_t e) { return (wire_status_t){e, NULL, NULL}; }
static wire_status_t bad_field(const char *field, const char *expected)
{
    return (wire_status_t){WIRE_BAD_FORMAT, field, expected};
}

/* ---- little-endian writer and reader; both flag running off the end instead of overrunning ---- */

typedef struct {
    uint8_t *buf;
    size_t cap, pos;
    bool overflow;
} writer_t;

static void w_bytes(writer_t *w, const uint8_t *d, size_t n)
{
    if (w->overflow || n > w->cap - w->pos) {
        w->overflow = true;
        return;
    }
    memcpy(&w->buf[w->pos], d, n);
    w->pos += n;
}
static void w_uint(writer_t *w, uint64_t v, size_t n)
{
    uint8_t b[8];
    for (size_t i = 0; i < n; i++) {
        b[i] = (uint8_t)(v >> (8u * i));
    }
    w_bytes(w, b, n);
}
static void w_u8(writer_t *w, uint8_t v) { w_uint(w, v, 1); }
static void w_u16(writer_t *w, uint16_t v) { w_uint(w, v, 2); }
static void w_u32(writer_t *w, uint32_t v) { w_uint(w, v, 4); }
static void w_u64(writer_t *w, uint64_t v) { w_uint(w, v, 8); }
static void w_i16(writer_t *w, int16_t v) { w_uint(w, (uint16_t)v, 2); }
static void w_i32(writer_t *w, int32_t v) { w_uint(w, (uint32_t)v, 4); }
static void w_f32(writer_t *w, float v)
{
    uint32_t bits;
    memcpy(&bits, &v, sizeof bits);
    w_u32(w, bits);
}
static void w_i16x3(writer_t *w, const int16_t v[3])
{
    for (int i = 0; i < 3; i++) {
        w_i16(w, v[i]);
    }
}

typedef struct {
    const uint8_t *p;
    size_t len, pos;
    bool short_read;
} reader_t;

static uint64_t r_uint(reader_t *r, size_t n)
{
    if (r->short_read || n > r->len - r->pos) {
        r->short_read = true;
        return 0u;
    }
    uint64_t v = 0u;
    for (size_t i = 0; i < n; i++) {
        v |= (uint64_t)r->p[r->pos + i] << (8u * i);
    }
    r->pos += n;
    return v;
}
static uint8_t r_u8(reader_t *r) { return (uint8_t)r_uint(r, 1); }
static uint16_t r_u16(reader_t *r) { return (uint16_t)r_uint(r, 2); }
static uint32_t r_u32(reader_t *r) { return (uint32_t)r_uint(r, 4); }
static uint64_t r_u64(reader_t *r) { return r_uint(r, 8); }
static int16_t r_i16(reader_t *r) { return (int16_t)r_u16(r); }
static int32_t r_i32(reader_t *r) { return (int32_t)r_u32(r); }
static float r_f32(reader_t *r)
{
    const uint32_t bits = r_u32(r);
    float v;
    memcpy(&v, &bits, sizeof v);
    return v;
}
static void r_i16x3(reader_t *r, int16_t v[3])
{
    for (int i = 0; i < 3; i++) {
        v[i] = r_i16(r);
    }
}

/* ---- field rules, shared by the encoder (which refuses) and the decoder (which rejects) ---- */

#define CHECK(cond, field, expected)                                                               \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            return bad_field(field, expected);                                                     \
        }                                                                                          \
    } while (0)

static wire_status_t check_imu(const wire_imu_t *m)
{
    CHECK(m->settings.gyro_range <= 3u, "gyro_range", "0..=3");
    CHECK(m->settings.accel_range <= 3u, "accel_range", "0..=3");
    CHECK(m->settings.mag_resolution <= 1u, "mag_resolution", "0 (14 bit) or 1 (16 bit)");
    CHECK(m->count >= 1u && m->count <= WIRE_MAX_WINDOW, "count", "1 to 8 samples");
    for (uint8_t i = 0; i < m->count; i++) {
        CHECK(i == 0u || m->samples[i].t_us > m->samples[i - 1u].t_us, "samples.t_us",
              "strictly increasing, oldest first");
    }
    for (uint8_t i = 0; i < m->count; i++) {
        CHECK((m->samples[i].flags & ~(WIRE_IMU_MAG_FRESH | WIRE_IMU_MAG_OVERFLOW)) == 0u, "samples.flags",
              "only bits 0 (mag fresh) and 1 (mag overflow)");
    }
    return status(WIRE_OK);
}

static wire_status_t check_haptic(const wire_haptic_t *h)
{
    CHECK(h->loop_state <= WIRE_LOOP_FAULT, "loop_state", "0..=3");
    CHECK(h->count >= 1u && h->count <= WIRE_MAX_WINDOW, "count", "1 to 8 samples");
    for (uint8_t i = 0; i < h->count; i++) {
        CHECK(i == 0u || h->samples[i].t_us > h->samples[i - 1u].t_us, "samples.t_us",
              "strictly increasing, oldest first");
    }
    for (uint8_t i = 0; i < h->count; i++) {
        CHECK((h->samples[i].flags & ~0x07u) == 0u, "samples.flags", "only bits 0..=2");
    }
    return status(WIRE_OK);
}

static bool finite_nonneg(float v) { return isfinite(v) && v >= 0.0f; }

static wire_status_t check_setpoint(const wire_setpoint_t *s)
{
    CHECK(s->mode <= 2u, "mode", "0 (free), 1 (couple) or 2 (push)");
    CHECK(finite_nonneg(s->stiffness_n_per_m), "stiffness_n_per_m", "finite and >= 0");
    CHECK(finite_nonneg(s->damping_n_s_per_m), "damping_n_s_per_m", "finite and >= 0");
    CHECK(finite_nonneg(s->force_max_n), "force_max_n", "finite and >= 0");
    return status(WIRE_OK);
}

static wire_status_t check_config(const wire_config_t *c)
{
    CHECK(c->gyro_range <= 3u, "gyro_range", "0..=3");
    CHECK(c->accel_range <= 3u, "accel_range", "0..=3");
    CHECK(c->mag_resolution <= 1u, "mag_resolution", "0 (14 bit) or 1 (16 bit)");
    CHECK(c->imu_rate_hz >= 1u && c->imu_rate_hz <= 1000u, "imu_rate_hz", "1..=1000");
    CHECK(c->dlpf_cfg <= 7u, "dlpf_cfg", "0..=7");
    CHECK(c->window >= 1u && c->window <= WIRE_MAX_WINDOW, "window", "1..=8");
    CHECK(c->haptic_report_hz >= 1u && c->haptic_report_hz <= 1000u, "haptic_report_hz", "1..=1000");
    CHECK(c->heartbeat_interval_ms > 0u, "heartbeat_interval_ms", "> 0");
    return status(WIRE_OK);
}

static wire_status_t check_packet(const wire_packet_t *p)
{
    switch (p->kind) {
    case WIRE_HELLO:
        CHECK(p->header.session == 0u, "session", "0 in a Hello");
        CHECK((p->u.hello.capabilities & ~0x3Fu) == 0u, "capabilities", "only bits 0..=5");
        return status(WIRE_OK);
    case WIRE_WELCOME:
        CHECK(p->header.session != 0u, "session", "not 0 in a Welcome");
        CHECK(p->u.welcome.heartbeat_interval_ms > 0u, "heartbeat_interval_ms", "> 0");
        CHECK(p->u.welcome.link_timeout_ms > p->u.welcome.heartbeat_interval_ms, "link_timeout_ms",
              "greater than heartbeat_interval_ms");
        return status(WIRE_OK);
    case WIRE_HEARTBEAT:
        CHECK((p->u.heartbeat.inputs & ~WIRE_INPUT_CLUTCH) == 0u, "inputs", "only bit 0 (clutch)");
        CHECK((p->u.heartbeat.status & ~0x0Fu) == 0u, "status", "only bits 0..=3");
        return status(WIRE_OK);
    case WIRE_IMU:
        return check_imu(&p->u.imu);
    case WIRE_HAPTIC:
        return check_haptic(&p->u.haptic);
    case WIRE_SETPOINT:
        return check_setpoint(&p->u.setpoint);
    case WIRE_CONFIG:
        return check_config(&p->u.config);
    case WIRE_PROMPT:
        CHECK(p->u.prompt.step <= 7u, "step", "0..=7");
        CHECK((p->u.prompt.sides & ~0x03u) == 0u, "sides", "only bits 0 (left) and 1 (right)");
        return status(WIRE_OK);
    case WIRE_PING:
    case WIRE_PONG:
        return status(WIRE_OK);
    }
    return bad_field("kind", "a known packet kind");
}

/* ---- payloads ---- */

static void write_payload(writer_t *w, const wire_packet_t *p)
{
    switch (p->kind) {
    case WIRE_HELLO:
        w_u64(w, p->u.hello.board_nonce);
        w_u8(w, p->u.hello.fw_major);
        w_u8(w, p->u.hello.fw_minor);
        w_u16(w, p->u.hello.fw_patch);
        w_u32(w, p->u.hello.capabilities);
        break;
    case WIRE_WELCOME:
        w_u64(w, p->u.welcome.board_nonce);
        w_u16(w, p->u.welcome.heartbeat_interval_ms);
        w_u16(w, p->u.welcome.link_timeout_ms);
        break;
    case WIRE_HEARTBEAT:
        w_u16(w, p->u.heartbeat.battery_mv);
        w_u8(w, p->u.heartbeat.inputs);
        w_u8(w, p->u.heartbeat.status);
        w_u16(w, p->u.heartbeat.rx_ok);
        w_u16(w, p->u.heartbeat.rx_rejected);
        w_u32(w, p->u.heartbeat.config_seq);
        break;
    case WIRE_PING:
        w_u32(w, p->u.ping.ping_id);
        break;
    case WIRE_PONG:
        w_u32(w, p->u.pong.ping_id);
        w_u64(w, p->u.pong.t_host_ping_us);
        w_u64(w, p->u.pong.t_board_rx_us);
        break;
    case WIRE_IMU: {
        const wire_imu_t *m = &p->u.imu;
        w_u8(w, m->settings.gyro_range);
        w_u8(w, m->settings.accel_range);
        w_u8(w, m->settings.mag_resolution);
        w_bytes(w, m->settings.asa, 3);
        w_u8(w, m->count);
        for (uint8_t i = 0; i < m->count; i++) {
            const wire_imu_sample_t *s = &m->samples[i];
            w_u64(w, s->t_us);
            w_i16x3(w, s->gyr);
            w_i16x3(w, s->acc);
            w_i16x3(w, s->mag);
            w_i16(w, s->temp);
            w_u8(w, s->flags);
        }
        break;
    }
    case WIRE_HAPTIC: {
        const wire_haptic_t *h = &p->u.haptic;
        w_u16(w, h->loop_rate_hz);
        w_u8(w, h->loop_state);
        w_u8(w, h->count);
        w_u32(w, h->setpoint_seq);
        for (uint8_t i = 0; i < h->count; i++) {
            const wire_haptic_sample_t *s = &h->samples[i];
            w_u64(w, s->t_us);
            w_i32(w, s->encoder_counts);
            w_i32(w, s->x_f_um);
            w_i16(w, s->motor_current_ma);
            w_i16(w, s->force_cmd_mn);
            w_u16(w, s->force_raw);
            w_u8(w, s->flags);
        }
        break;
    }
    case WIRE_SETPOINT:
        w_u64(w, p->u.setpoint.t_board_us);
        w_i32(w, p->u.setpoint.x_g_um);
        w_i32(w, p->u.setpoint.v_g_um_s);
        w_f32(w, p->u.setpoint.stiffness_n_per_m);
        w_f32(w, p->u.setpoint.damping_n_s_per_m);
        w_f32(w, p->u.setpoint.force_max_n);
        w_u8(w, p->u.setpoint.mode);
        break;
    case WIRE_CONFIG:
        w_u16(w, p->u.config.imu_rate_hz);
        w_u8(w, p->u.config.gyro_range);
        w_u8(w, p->u.config.accel_range);
        w_u8(w, p->u.config.mag_resolution);
        w_u8(w, p->u.config.dlpf_cfg);
        w_u8(w, p->u.config.window);
        w_u16(w, p->u.config.haptic_report_hz);
        w_u16(w, p->u.config.heartbeat_interval_ms);
        break;
    case WIRE_PROMPT:
        w_u8(w, p->u.prompt.step);
        w_u8(w, p->u.prompt.attempt);
        w_u8(w, p->u.prompt.sides);
        w_u8(w, 0u); /* reserved */
        break;
    }
}

size_t wire_encode(const wire_packet_t *p, const uint8_t key[WIRE_KEY_LEN], uint8_t *out, size_t cap,
                   wire_status_t *st)
{
    *st = check_packet(p);
    if (st->error != WIRE_OK) {
        return 0u;
    }
    writer_t w = {out, cap, 0u, false};
    w_bytes(&w, MAGIC, 2);
    w_u8(&w, WIRE_VERSION);
    w_u8(&w, (uint8_t)p->kind);
    w_u8(&w, p->header.board_id);
    w_u8(&w, 0u); /* reserved */
    w_u16(&w, 0u); /* payload_len, filled in below */
    w_u32(&w, p->header.session);
    w_u32(&w, p->header.seq);
    w_u64(&w, p->header.t_us);
    write_payload(&w, p);
    const size_t body_len = w.pos;
    const uint8_t no_tag[WIRE_TAG_LEN] = {0};
    w_bytes(&w, no_tag, sizeof no_tag);
    if (w.overflow) {
        *st = status(WIRE_BUFFER_TOO_SMALL);
        return 0u;
    }
    const size_t payload_len = body_len - WIRE_HEADER_LEN;
    out[6] = (uint8_t)payload_len;
    out[7] = (uint8_t)(payload_len >> 8);
    mac_tag(key, out, body_len, &out[body_len]);
    return body_len + WIRE_TAG_LEN;
}

/* Fixed payload lengths by kind; 0 for the variable ones (IMU, haptic). */
static size_t fixed_len(wire_kind_t kind)
{
    switch (kind) {
    case WIRE_HELLO:
        return 16u;
    case WIRE_WELCOME:
    case WIRE_HEARTBEAT:
        return 12u;
    case WIRE_PING:
        return 4u;
    case WIRE_PONG:
        return 20u;
    case WIRE_SETPOINT:
        return 29u;
    case WIRE_CONFIG:
        return 11u;
    case WIRE_PROMPT:
        return 4u;
    case WIRE_IMU:
    case WIRE_HAPTIC:
        return 0u;
    }
    return 0u;
}

static bool known_kind(uint8_t k)
{
    static const uint8_t KINDS[] = {WIRE_HELLO, WIRE_HEARTBEAT, WIRE_PONG,     WIRE_IMU,   WIRE_HAPTIC,
                                    WIRE_WELCOME, WIRE_PING,    WIRE_SETPOINT, WIRE_CONFIG, WIRE_PROMPT};
    for (size_t i = 0; i < sizeof KINDS; i++) {
        if (KINDS[i] == k) {
            return true;
        }
    }
    return false;
}

#define NEED(r)                                                                                    \
    do {                                                                                           \
        if ((r)->short_read) {                                                                     \
            return status(WIRE_BAD_LENGTH);                                                        \
        }                                                                                          \
    } while (0)

static wire_status_t read_imu(reader_t *r, wire_imu_t *m)
{
    m->settings.gyro_range = r_u8(r);
    NEED(r);
    CHECK(m->settings.gyro_range <= 3u, "gyro_range", "0..=3");
    m->settings.accel_range = r_u8(r);
    NEED(r);
    CHECK(m->settings.accel_range <= 3u, "accel_range", "0..=3");
    m->settings.mag_resolution = r_u8(r);
    NEED(r);
    CHECK(m->settings.mag_resolution <= 1u, "mag_resolution", "0 (14 bit) or 1 (16 bit)");
    for (int i = 0; i < 3; i++) {
        m->settings.asa[i] = r_u8(r);
    }
    const uint8_t count = r_u8(r);
    NEED(r);
    if (r->len != WIRE_IMU_SETTINGS_LEN + (size_t)count * WIRE_IMU_SAMPLE_LEN) {
        return status(WIRE_BAD_LENGTH);
    }
    CHECK(count <= WIRE_MAX_WINDOW, "count", "1 to 8 samples");
    m->count = count;
    for (uint8_t i = 0; i < count; i++) {
        wire_imu_sample_t *s = &m->samples[i];
        s->t_us = r_u64(r);
        r_i16x3(r, s->gyr);
        r_i16x3(r, s->acc);
        r_i16x3(r, s->mag);
        s->temp = r_i16(r);
        s->flags = r_u8(r);
    }
    return status(WIRE_OK);
}

static wire_status_t read_haptic(reader_t *r, wire_haptic_t *h)
{
    h->loop_rate_hz = r_u16(r);
    h->loop_state = r_u8(r);
    NEED(r);
    CHECK(h->loop_state <= WIRE_LOOP_FAULT, "loop_state", "0..=3");
    const uint8_t count = r_u8(r);
    h->setpoint_seq = r_u32(r);
    NEED(r);
    if (r->len != WIRE_HAPTIC_HEAD_LEN + (size_t)count * WIRE_HAPTIC_SAMPLE_LEN) {
        return status(WIRE_BAD_LENGTH);
    }
    CHECK(count <= WIRE_MAX_WINDOW, "count", "1 to 8 samples");
    h->count = count;
    for (uint8_t i = 0; i < count; i++) {
        wire_haptic_sample_t *s = &h->samples[i];
        s->t_us = r_u64(r);
        s->encoder_counts = r_i32(r);
        s->x_f_um = r_i32(r);
        s->motor_current_ma = r_i16(r);
        s->force_cmd_mn = r_i16(r);
        s->force_raw = r_u16(r);
        s->flags = r_u8(r);
    }
    return status(WIRE_OK);
}

static wire_status_t read_payload(reader_t *r, wire_packet_t *p)
{
    const size_t fixed = fixed_len(p->kind);
    if (fixed != 0u && r->len != fixed) {
        return status(WIRE_BAD_LENGTH);
    }
    switch (p->kind) {
    case WIRE_HELLO:
        p->u.hello.board_nonce = r_u64(r);
        p->u.hello.fw_major = r_u8(r);
        p->u.hello.fw_minor = r_u8(r);
        p->u.hello.fw_patch = r_u16(r);
        p->u.hello.capabilities = r_u32(r);
        break;
    case WIRE_WELCOME:
        p->u.welcome.board_nonce = r_u64(r);
        p->u.welcome.heartbeat_interval_ms = r_u16(r);
        p->u.welcome.link_timeout_ms = r_u16(r);
        break;
    case WIRE_HEARTBEAT:
        p->u.heartbeat.battery_mv = r_u16(r);
        p->u.heartbeat.inputs = r_u8(r);
        p->u.heartbeat.status = r_u8(r);
        p->u.heartbeat.rx_ok = r_u16(r);
        p->u.heartbeat.rx_rejected = r_u16(r);
        p->u.heartbeat.config_seq = r_u32(r);
        break;
    case WIRE_PING:
        p->u.ping.ping_id = r_u32(r);
        break;
    case WIRE_PONG:
        p->u.pong.ping_id = r_u32(r);
        p->u.pong.t_host_ping_us = r_u64(r);
        p->u.pong.t_board_rx_us = r_u64(r);
        break;
    case WIRE_IMU:
        return read_imu(r, &p->u.imu);
    case WIRE_HAPTIC:
        return read_haptic(r, &p->u.haptic);
    case WIRE_SETPOINT:
        p->u.setpoint.t_board_us = r_u64(r);
        p->u.setpoint.x_g_um = r_i32(r);
        p->u.setpoint.v_g_um_s = r_i32(r);
        p->u.setpoint.stiffness_n_per_m = r_f32(r);
        p->u.setpoint.damping_n_s_per_m = r_f32(r);
        p->u.setpoint.force_max_n = r_f32(r);
        p->u.setpoint.mode = r_u8(r);
        break;
    case WIRE_CONFIG:
        p->u.config.imu_rate_hz = r_u16(r);
        p->u.config.gyro_range = r_u8(r);
        p->u.config.accel_range = r_u8(r);
        p->u.config.mag_resolution = r_u8(r);
        p->u.config.dlpf_cfg = r_u8(r);
        p->u.config.window = r_u8(r);
        p->u.config.haptic_report_hz = r_u16(r);
        p->u.config.heartbeat_interval_ms = r_u16(r);
        break;
    case WIRE_PROMPT:
        p->u.prompt.step = r_u8(r);
        p->u.prompt.attempt = r_u8(r);
        p->u.prompt.sides = r_u8(r);
        if (r_u8(r) != 0u) {
            return bad_field("reserved", "0");
        }
        break;
    }
    return status(WIRE_OK);
}

wire_status_t wire_decode(const uint8_t *bytes, size_t len, const uint8_t key[WIRE_KEY_LEN], wire_packet_t *out)
{
    memset(out, 0, sizeof *out);
    const size_t min = WIRE_HEADER_LEN + WIRE_TAG_LEN;
    if (len < min) {
        return status(WIRE_TRUNCATED);
    }
    if (bytes[0] != MAGIC[0] || bytes[1] != MAGIC[1]) {
        return bad_field("magic", "\"HS\"");
    }
    if (bytes[2] != WIRE_VERSION) {
        return status(WIRE_UNKNOWN_VERSION);
    }
    const size_t payload_len = (size_t)bytes[6] | ((size_t)bytes[7] << 8);
    if (len < min + payload_len) {
        return status(WIRE_TRUNCATED);
    }
    if (len > min + payload_len) {
        return status(WIRE_BAD_LENGTH);
    }
    const size_t body_len = WIRE_HEADER_LEN + payload_len;
    if (!mac_verify(key, bytes, body_len, &bytes[body_len])) {
        return status(WIRE_BAD_MAC);
    }
    reader_t h = {bytes, WIRE_HEADER_LEN, 4u, false};
    const uint8_t kind = bytes[3];
    out->header.board_id = r_u8(&h);
    const uint8_t reserved = r_u8(&h);
    (void)r_u16(&h); /* payload_len, checked above */
    out->header.session = r_u32(&h);
    out->header.seq = r_u32(&h);
    out->header.t_us = r_u64(&h);
    CHECK(reserved == 0u, "reserved", "0");
    CHECK(known_kind(kind), "kind", "a known packet kind");
    out->kind = (wire_kind_t)kind;
    reader_t r = {&bytes[WIRE_HEADER_LEN], payload_len, 0u, false};
    const wire_status_t st = read_payload(&r, out);
    if (st.error != WIRE_OK) {
        return st;
    }
    return check_packet(out);
}
