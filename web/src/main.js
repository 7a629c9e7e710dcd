// The dashboard: one WebSocket to the server (/ws) carries the pipeline's state at a bounded rate
// and the operator's commands back. Tests read `window.hapsuit` (the last state, the scene).
// The server hears only this run's pages (spec/dashboard.md, "Security"): the page's URL carries
// the run's token, which the server also keeps as an HttpOnly cookie; the page takes it off the
// address bar (and so out of the history) and presents it when it opens the socket.
import { SceneView } from './scene.js';
import { PinchPlot } from './plots.js';
import { renderAccess, renderBoards, renderCalibration, renderRecording, renderSkill, renderTeleop, renderWarnings } from './panels.js';

const view = new SceneView(document.getElementById('scene'));
const plots = { left: new PinchPlot(document.getElementById('plot-left'), 'left'),
                right: new PinchPlot(document.getElementById('plot-right'), 'right') };
const app = { state: null, frames: 0, scene: view, robotReady: null, replies: [], role: null };
window.hapsuit = app;

const token = new URLSearchParams(location.search).get('token');
if (token !== null) history.replaceState(null, '', location.pathname);

let socket = null;
function send(name, args = {}) {
  if (socket && socket.readyState === WebSocket.OPEN) socket.send(JSON.stringify({ type: 'command', name, ...args }));
}
app.send = send;

function connect() {
  const query = token !== null ? `?token=${encodeURIComponent(token)}` : '';
  socket = new WebSocket(`${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/ws${query}`);
  const status = document.getElementById('link-status');
  let opened = false;
  socket.onopen = () => { opened = true; status.textContent = 'connected'; status.className = 'ok'; };
  socket.onclose = () => {
    // A socket refused at its upgrade never opens (the browser gives no reason): most often a page
    // kept from an earlier run, whose token this run's server does not know.
    status.textContent = opened ? 'disconnected, retrying' : 'refused or unreachable: open the URL `hapsuit run` printed; retrying';
    status.className = 'bad';
    setTimeout(connect, 1000);
  };
  socket.onmessage = (ev) => {
    const msg = JSON.parse(ev.data);
    if (msg.type === 'hello') onHello(msg);
    else if (msg.type === 'state') {
      // Drawn (or failed to): the server sends the next state (spec/dashboard.md).
      try { onState(msg); } finally { socket.send('{"type":"ack"}'); }
    }
    else if (msg.type === 'reply') onReply(msg);
  };
}

// What this page may do: an operator's commands; a viewer's page watches and keeps the e-stop.
function onHello(h) {
  app.role = h.role;
  document.body.classList.toggle('viewer', h.role !== 'operator');
  document.getElementById('role').textContent = h.role === 'operator' ? '' : 'view only (e-stop allowed)';
}

function onState(s) {
  app.state = s;
  app.frames += 1;
  view.update(s);
  // The pipeline clock counts from the Unix epoch (scaled when the simulation runs faster).
  document.getElementById('clock').textContent = `pipeline ${new Date(s.t_us / 1000).toISOString().slice(11, 22)} UTC`;
  renderBoards(document.querySelector('#boards tbody'), s.boards || []);
  renderCalibration(s.calibration || {});
  renderTeleop(s.teleop || {}, s.robot || {}, s.skill || null);
  renderSkill(document.getElementById('skill'), s.skill || null);
  renderAccess(document.getElementById('access'), s.dashboard || {});
  renderRecording(s.recording || {});
  renderWarnings(document.getElementById('warnings'), s.warnings || []);
  for (const side of ['left', 'right']) {
    const h = (s.haptics || {})[side];
    if (h) { plots[side].push(s.t_us / 1e6, h.x_f_m, h.x_g_m, h.force_n); plots[side].draw(); }
  }
}

// The server's answer to a command: shown until the next one.
function onReply(r) {
  app.replies.push(r);
  const el = document.getElementById('reply');
  el.textContent = `${r.name}: ${r.message}`;
  el.className = r.ok ? 'ok' : 'bad';
}

async function start() {
  const cfg = await (await fetch('/config.json')).json();
  app.robotReady = view.loadRobot(cfg.urdf_url, cfg.mesh_url, cfg.meshes);
  await app.robotReady;
  connect();
}

// Every button sends the one command it names, whatever state the page last drew: a click on
// "Disengage left" never engages anything (spec/dashboard.md's commands).
document.getElementById('estop').onclick = () => send('estop');
document.getElementById('release-estop').onclick = () => send('release_estop');
for (const side of ['left', 'right']) {
  document.getElementById(`engage-${side}`).onclick = () => send('engage', { side });
  document.getElementById(`disengage-${side}`).onclick = () => send('disengage', { side });
}
document.getElementById('cal-start').onclick = () => send('calibrate_start');
document.getElementById('cal-retry').onclick = () => send('calibrate_retry');
document.getElementById('cal-quick').onclick = () => send('recalibrate_n');
document.getElementById('cal-save').onclick = () => send('save_calibration', { subject: document.getElementById('cal-name').value });
document.getElementById('cal-load').onclick = () => send('load_calibration', { subject: document.getElementById('cal-name').value });
document.getElementById('rec-toggle').onclick = () => send(app.state?.recording?.active ? 'record_stop' : 'record_start');
start();
