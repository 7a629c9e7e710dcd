// The status, calibration, teleoperation and recording panels, redrawn from each state message.
const fmt = (v, d = 1) => (v === null || v === undefined || Number.isNaN(v) ? '–' : Number(v).toFixed(d));

export function renderBoards(tbody, boards) {
  tbody.innerHTML = '';
  for (const b of boards) {
    const tr = document.createElement('tr');
    tr.dataset.board = b.id;
    tr.className = b.connected ? 'ok' : 'bad';
    const cells = [b.id, b.kind, b.connected ? 'connected' : 'lost', fmt(b.rate_hz), fmt(b.loss_pct),
      b.rejected ?? 0, fmt(b.battery_v, 2), fmt(b.clock_bound_ms, 2), fmt(b.clock_drift_ppm, 0), fmt(b.last_seen_ms, 0)];
    for (const c of cells) { const td = document.createElement('td'); td.textContent = c; tr.appendChild(td); }
    tbody.appendChild(tr);
  }
}

const STAGES = { idle: 'not calibrated', warm_up: 'warm-up: move every sensor around', n: 'N-pose', t: 'T-pose', f: 'F-pose',
  done: 'calibrated', refused: 'refused' };

export function renderCalibration(cal) {
  const stage = document.getElementById('cal-stage');
  const name = cal.stage || 'idle';
  const capturing = ['n', 't', 'f'].includes(name);
  const countdown = capturing || name === 'warm_up' ? ` — ${fmt(cal.countdown_s)} s` : '';
  stage.textContent = `${STAGES[name] || name}${countdown}${cal.message ? ': ' + cal.message : ''}`;
  stage.className = name === 'refused' ? 'bad' : (name === 'done' ? 'ok' : '');
  stage.dataset.stage = name;
  const mag = document.getElementById('cal-magcal');
  mag.innerHTML = '';
  for (const [sensor, p] of Object.entries(cal.magcal || {})) {
    const row = document.createElement('div');
    row.className = 'magcal';
    row.dataset.sensor = sensor;
    row.dataset.progress = p;
    const pct = Math.round(100 * p);
    row.innerHTML = `<span class="label"></span><span class="track"><span class="bar" style="width:${pct}%"></span></span> ${pct} %`;
    row.firstChild.textContent = sensor;
    mag.appendChild(row);
  }
  const tbody = document.querySelector('#cal-residuals tbody');
  tbody.innerHTML = '';
  for (const [sensor, r] of Object.entries(cal.residuals_deg || {})) {
    const tr = document.createElement('tr');
    tr.dataset.sensor = sensor;
    tr.innerHTML = `<td></td><td class="${r > 10 ? 'bad' : 'ok'}">${fmt(r)}°</td>`;
    tr.firstChild.textContent = sensor;
    tbody.appendChild(tr);
  }
  document.getElementById('cal-retry').disabled = name !== 'refused';
}

// The e-stop latch, each arm's engagement and why it holds, and the robot's own state; during a
// skill run (`hapsuit pbd run --dashboard`) the engaged arm follows the skill, not the operator.
export function renderTeleop(t, robot, skill = null) {
  const latched = !!t.estop;
  const estop = document.getElementById('estop');
  estop.classList.toggle('active', latched);
  estop.textContent = latched ? 'E-STOP LATCHED' : 'EMERGENCY STOP';
  document.getElementById('release-estop').disabled = !latched;
  for (const side of ['left', 'right']) {
    const on = !!(t.engaged && t.engaged[side]);
    const why = (t.hold || {})[side];
    const cell = document.getElementById(`arm-${side}`);
    const follows = skill && skill.side === side ? 'engaged: the skill drives it' : 'engaged: following the operator';
    cell.textContent = on ? follows : `holds${why ? ': ' + why : ''}`;
    cell.className = `arm ${on ? 'ok' : 'bad'}`;
    cell.dataset.engaged = on;
    document.getElementById(`engage-${side}`).classList.toggle('on', on);
  }
  const r = document.getElementById('robot-state');
  r.textContent = `robot ${robot.enabled ? 'enabled' : 'disabled'}${robot.error ? ': ' + robot.error : ''}`;
  r.className = robot.enabled && !robot.error ? 'ok' : 'bad';
  r.dataset.enabled = !!robot.enabled;
}

// Who else watches, and how many pages or sockets the server refused (not this run's).
export function renderAccess(el, d) {
  const viewers = (d.pages || {}).viewer || 0;
  const refused = Object.values(d.refused || {}).reduce((a, b) => a + b, 0);
  el.textContent = [viewers ? `${viewers} viewer${viewers > 1 ? 's' : ''}` : '', refused ? `${refused} refused` : '']
    .filter((x) => x).join(' · ');
  el.title = `refused: ${JSON.stringify(d.refused || {})}`;
}

export function renderRecording(r) {
  const toggle = document.getElementById('rec-toggle');
  toggle.textContent = r.active ? 'Stop recording' : 'Start recording';
  toggle.classList.toggle('on', !!r.active);
  document.getElementById('rec-path').textContent = r.active ? `recording to ${r.path}` : '';
  const list = document.getElementById('rec-list');
  list.innerHTML = '';
  for (const f of r.files || []) { const li = document.createElement('li'); li.textContent = f; list.appendChild(li); }
}

export function renderWarnings(el, warnings) {
  el.innerHTML = '';
  for (const w of warnings) { const div = document.createElement('div'); div.className = 'warning'; div.textContent = `⚠ ${w}`; el.appendChild(div); }
}

// A skill run's progress (spec/dashboard.md's `skill`): its file, phase and time, or how it ended;
// empty outside a skill run.
export function renderSkill(el, k) {
  if (!k) { el.textContent = ''; el.className = ''; delete el.dataset.phase; return; }
  const where = `ball (${k.object_xy_m.map((v) => fmt(v, 2)).join(', ')}) → (${k.target_xy_m.map((v) => fmt(v, 2)).join(', ')})`;
  const now = k.done ? (k.stopped ? `stopped: ${k.stopped}` : 'done') : (k.phase || 'starting');
  el.textContent = `skill ${k.file}, ${k.side} arm, ${where}: ${now}, ${fmt(k.t_s)} s`;
  el.className = k.stopped ? 'bad' : (k.done ? 'ok' : '');
  el.dataset.phase = k.done ? 'done' : (k.phase || '');
}
