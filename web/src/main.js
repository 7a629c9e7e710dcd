// The dashboard: one WebSocket to the server (/ws) carries the pipeline's state at a bounded rate
// and the operator's commands back. Tests read `window.hapsuit` (the last state, the scene).
import { SceneView } from './scene.js';
import { PinchPlot } from './plots.js';
import { renderBoards, renderCalibration, renderRecording, renderTeleop, renderWarnings } from './panels.js';

const view = new SceneView(document.getElementById('scene'));
const plots = { left: new PinchPlot(document.getElementById('plot-left'), 'left'),
                right: new PinchPlot(document.getElementById('plot-right'), 'right') };
const app = { state: null, frames: 0, scene: view, robotReady: null, replies: [] };
window.hapsuit = app;

let socket = null;
function send(name, args = {}) {
  if (socket && socket.readyState === WebSocket.OPEN) socket.send(JSON.stringify({ type: 'command', name, ...args }));
}
app.send = send;

function connect() {
  socket = new WebSocket(`${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/ws`);
  const status = document.getElementById('link-status');
  socket.onopen = () => { status.textContent = 'connected'; status.className = 'ok'; };
  socket.onclose = () => { status.textContent = 'disconnected, retrying'; status.className = 'bad'; setTimeout(connect, 1000); };
  socket.onmessage = (ev) => {
    const msg = JSON.parse(ev.data);
    if (msg.type === 'state') {
      // Drawn (or failed to): the server sends the next state (spec/dashboard.md).
      try { onState(msg); } finally { socket.send('{"type":"ack"}'); }
    }
    else if (msg.type === 'reply') onReply(msg);
  };
}

function onState(s) {
  app.state = s;
  app.frames += 1;
  view.update(s);
  // The pipeline clock counts from the Unix epoch (scaled when the simulation runs faster).
  document.getElementById('clock').textContent = `pipeline ${new Date(s.t_us / 1000).toISOString().slice(11, 22)} UTC`;
  renderBoards(document.querySelector('#boards tbody'), s.boards || []);
  renderCalibration(s.calibration || {});
  renderTeleop(s.teleop || {});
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

document.getElementById('estop').onclick = () => send(app.state?.teleop?.estop ? 'release_estop' : 'estop');
for (const side of ['left', 'right']) {
  document.getElementById(`engage-${side}`).onclick = () =>
    send(app.state?.teleop?.engaged?.[side] ? 'disengage' : 'engage', { side });
}
document.getElementById('cal-start').onclick = () => send('calibrate_start');
document.getElementById('cal-retry').onclick = () => send('calibrate_retry');
document.getElementById('cal-quick').onclick = () => send('recalibrate_n');
document.getElementById('cal-save').onclick = () => send('save_calibration', { subject: document.getElementById('cal-name').value });
document.getElementById('cal-load').onclick = () => send('load_calibration', { subject: document.getElementById('cal-name').value });
document.getElementById('rec-toggle').onclick = () => send(app.state?.recording?.active ? 'record_stop' : 'record_start');
start();
