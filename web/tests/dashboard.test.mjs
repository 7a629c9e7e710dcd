// The page in real headless chromium against the real chain (tests/live_server.py): the simulated
// suit's nine boards on UDP → the live pipeline → the simulated Baxter, on one scaled clock. Every
// board shows connected; the wizard shows the magnetometer calibration, then the poses, and ends
// calibrated with each sensor's residual (the later tests run on that calibration); it is saved and
// loaded; what the 3-D view draws is the state the server sent (within 1 mm); a recording starts,
// stops and is listed; the emergency stop holds the simulated robot until released; another page in
// the browser cannot open the dashboard's socket; a viewer's page watches and may only stop. Screenshots in web/test-artifacts/.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { createServer } from 'node:http';
import { mkdtempSync, readFileSync, rmSync, existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { artefacts, clickCommand, openLiveDashboard } from './browser.mjs';

// Simulated seconds per real second: the suit's protocol (~40 s) and task (~34 s) take ~50 s,
// and the tests that need the operator moving (skeleton, emergency stop) run during the task.
const CLOCK_SCALE = '1.5';
const BOARDS = ['torso', 'left_upperarm', 'left_forearm', 'left_hand', 'right_upperarm', 'right_forearm',
  'right_hand', 'left_pinch', 'right_pinch'];
const IMUS = BOARDS.slice(0, 7);
// Another site, which the browser resolves to this host.
const EVIL_SITE = 'evil.example';
let live, server, browser, page, out;

before(async () => {
  out = mkdtempSync(path.join(tmpdir(), 'hapsuit-dash-'));
  live = await openLiveDashboard(out, [CLOCK_SCALE], { launchArgs: [`--host-resolver-rules=MAP ${EVIL_SITE} 127.0.0.1`] });
  ({ server, browser, page } = live);
});

after(async () => {
  if (live) await live.close();
  if (out) rmSync(out, { recursive: true, force: true });
  if (live) assert.deepEqual(live.errors, [], 'no errors on the page');
});

const state = () => page.evaluate(() => window.hapsuit.state);
const command = (selector) => clickCommand(page, selector);

test('every board of the suit is listed as connected', async () => {
  await page.waitForFunction(() => {
    const rows = [...document.querySelectorAll('#boards tbody tr')];
    // Connected, and the IMU boards' packet rates past their first second.
    return rows.length === 9 && rows.every((tr) => tr.cells[2].textContent === 'connected')
      && rows.slice(0, 7).every((tr) => Number(tr.cells[3].textContent) > 50);
  }, null, { timeout: 20000 });
  const rows = await page.$$eval('#boards tbody tr', (trs) => trs.map((tr) => [tr.dataset.board, tr.cells[1].textContent, Number(tr.cells[3].textContent)]));
  assert.deepEqual(rows.map((r) => r[0]), BOARDS);
  assert.deepEqual(rows.map((r) => r[1]), [...Array(7).fill('imu'), 'haptic', 'haptic']);
  for (const [id, , rate] of rows.slice(0, 7)) assert.ok(rate > 50 && rate < 200, `${id}: ${rate} packets/s`);
  await page.screenshot({ path: path.join(artefacts, 'dashboard-boards.png') });
});

test('the wizard shows each sensor\'s magnetometer calibration, then the N-, T- and F-poses, and calibrates', async () => {
  const stages = [];
  const magcal = [];
  let s;
  for (const deadline = Date.now() + 60000; Date.now() < deadline;) {
    s = await page.evaluate(() => ({
      stage: document.getElementById('cal-stage').dataset.stage,
      bars: Object.fromEntries([...document.querySelectorAll('#cal-magcal .magcal')].map((d) => [d.dataset.sensor, Number(d.dataset.progress)])),
      sent: window.hapsuit.state.calibration.magcal,
    }));
    if (stages.at(-1) !== s.stage) stages.push(s.stage);
    if (s.stage === 'warm_up') magcal.push(s);
    if (s.stage === 'done' || s.stage === 'refused') break;
    await page.waitForTimeout(100);
  }
  const order = stages.filter((x) => ['warm_up', 'n', 't', 'f', 'done', 'refused'].includes(x));
  const { message } = (await state()).calibration;
  assert.deepEqual(order, ['warm_up', 'n', 't', 'f', 'done'], `stages seen: ${stages} (${message})`);
  // The bars are the pipeline's progress, one per IMU; they start short of full, only grow, and
  // every sensor's offset is learned by the end of the warm-up (the torso's too, which turns round
  // and bends but never tips over).
  assert.ok(magcal.length > 5);
  for (const m of magcal) {
    assert.deepEqual(Object.keys(m.bars).sort(), [...IMUS].sort());
    assert.deepEqual(m.bars, m.sent);
  }
  for (const name of IMUS) {
    const p = magcal.map((m) => m.bars[name]);
    assert.ok(p.every((v, i) => i === 0 || v >= p[i - 1]), `${name}: ${p}`);
  }
  assert.ok(IMUS.some((n) => magcal[0].bars[n] < 1), `full from the start: ${JSON.stringify(magcal[0].bars)}`);
  const last = magcal.at(-1).bars;
  assert.deepEqual(IMUS.filter((n) => last[n] !== 1), [], `magnetometer calibrations at the end of the warm-up: ${JSON.stringify(last)}`);
  await page.screenshot({ path: path.join(artefacts, 'dashboard-calibration.png') });

  // Calibrated: the page says so, lists the 7 sensors' residuals, and has nothing to retry.
  assert.match(await page.textContent('#cal-stage'), /^calibrated/);
  const residuals = await page.$$eval('#cal-residuals tbody tr', (trs) => trs.map((tr) => tr.dataset.sensor));
  assert.deepEqual(residuals.sort(), [...IMUS].sort());
  assert.equal(await page.isDisabled('#cal-retry'), true);
});

test('the drawn skeleton, sensors, robot, table and objects are the state the server sent, within 1 mm', async () => {
  await page.waitForFunction(() => Object.keys(window.hapsuit.state.human.points_torso_m).length === 10
    && window.hapsuit.state.human.sensors.length === 7, null, { timeout: 10000 });
  const moved = { human: 0, robot: 0 };
  let previous = null;
  for (let i = 0; i < 4; i++) {  // four instants: the operator moves between them
    const f = await page.evaluate(() => {
      const s = window.hapsuit.state, v = window.hapsuit.scene;
      return { t: s.t_us, drawnHuman: v.humanPoints(), sentHuman: s.human.points_torso_m, drawnSensors: v.sensorPoses(),
        sentSensors: s.human.sensors, drawnRobot: v.robotLinkPositions(Object.keys(s.robot.links_m)), sentRobot: s.robot.links_m,
        drawnObjects: v.objectPositions(), sentObjects: s.robot.objects, sentTable: s.robot.table };
    });
    const check = (drawn, sent, what) => {
      assert.deepEqual(Object.keys(drawn).sort(), Object.keys(sent).sort(), what);
      for (const [name, p] of Object.entries(sent)) {
        const d = Math.hypot(...p.map((v, k) => v - drawn[name][k]));
        assert.ok(d < 1e-3, `${what} ${name}: drawn ${drawn[name]} vs sent ${p} (${(d * 1000).toFixed(2)} mm)`);
      }
    };
    check(f.drawnHuman, f.sentHuman, 'skeleton');
    check(f.drawnRobot, f.sentRobot, 'robot');
    // The robot world's table and objects, where the robot world has them.
    assert.equal(f.sentObjects.length, 3);
    check(f.drawnObjects.objects, Object.fromEntries(f.sentObjects.map((o) => [o.name, o.p_m])), 'object');
    assert.ok(Math.abs(f.drawnObjects.table_top_z_m - f.sentTable.top_z_m) < 1e-9, `table top ${f.drawnObjects.table_top_z_m}`);
    check(Object.fromEntries(Object.entries(f.drawnSensors).map(([n, x]) => [n, x.p_m])),
      Object.fromEntries(f.sentSensors.map((x) => [x.name, x.p_m])), 'sensor');
    for (const x of f.sentSensors) {
      const q = f.drawnSensors[x.name].q;
      const dot = Math.abs(q.reduce((acc, v, k) => acc + v * x.q[k], 0));
      assert.ok(2 * Math.acos(Math.min(1, dot)) < 1e-3, `sensor ${x.name}: drawn ${q} vs sent ${x.q}`);
    }
    if (previous) {
      moved.human = Math.max(moved.human, ...Object.keys(f.sentHuman).map((n) => Math.hypot(...f.sentHuman[n].map((v, k) => v - previous.sentHuman[n][k]))));
    }
    previous = f;
    await page.waitForTimeout(400);
  }
  assert.ok(moved.human > 1e-3, `the operator's skeleton moved ${moved.human} m over the instants`);
  // The canvas shows it: the robot's red, the skeleton's light joints and the sensors' orange.
  const pixels = await page.evaluate(() => {
    const src = window.hapsuit.scene.renderer.domElement;
    const c = document.createElement('canvas');
    c.width = src.width; c.height = src.height;
    const g = c.getContext('2d');
    g.drawImage(src, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    const n = { robot: 0, joints: 0, sensors: 0 };
    for (let i = 0; i < d.length; i += 4) {
      const [r, gr, b] = [d[i], d[i + 1], d[i + 2]];
      if (r > 100 && gr < 60 && b < 60) n.robot++;
      else if (r > 170 && gr > 170 && b > 170) n.joints++;
      else if (r > 170 && gr > 90 && gr < 190 && b < 80) n.sensors++;
    }
    return n;
  });
  assert.ok(pixels.robot > 5000 && pixels.joints > 20 && pixels.sensors > 20, `pixels drawn: ${JSON.stringify(pixels)}`);
  await page.screenshot({ path: path.join(artefacts, 'dashboard.png') });
});

test('the emergency stop holds the simulated robot, latched until released', async () => {
  const joints = async () => (await state()).robot.joints;
  const change = (a, b) => Math.max(...Object.keys(a).map((n) => Math.abs(a[n] - b[n])));
  // The simulated operator engages through its clutch; when no arm is engaged, the page engages one.
  let moving = 0;
  for (const deadline = Date.now() + 12000; Date.now() < deadline && moving < 1e-3;) {
    if (!Object.values((await state()).teleop.engaged).some((e) => e)) await command('#engage-right');
    const a = await joints();
    await page.waitForTimeout(300);
    moving = change(a, await joints());
  }
  assert.ok(moving >= 1e-3, `the robot never moved (${moving} rad in 0.3 s)`);
  assert.match(await page.textContent('#estop-note'), /does not replace the robot's hardware e-stop/);
  assert.ok(await page.isVisible('#estop-note'));
  assert.equal(await page.isDisabled('#release-estop'), true, 'nothing to release');
  const reply = await command('#estop');
  assert.equal(reply.ok, true);
  await page.waitForFunction(() => window.hapsuit.state.teleop.estop === true, null, { timeout: 2000 });
  assert.match(await page.textContent('#estop'), /E-STOP LATCHED/);
  for (const side of ['left', 'right']) assert.match(await page.textContent(`#arm-${side}`), /^holds: .*emergency stop/);
  await page.waitForTimeout(200);
  const held = await joints();
  await page.waitForTimeout(1000);
  const after1s = await joints();
  assert.ok(change(held, after1s) < 1e-4, `joints changed by ${change(held, after1s)} rad while held (moving: ${moving} rad/0.3 s)`);
  await page.screenshot({ path: path.join(artefacts, 'dashboard-estop.png') });
  assert.equal((await command('#estop')).ok, true, 'a second stop: still latched');
  assert.equal((await state()).teleop.estop, true);
  assert.equal((await command('#release-estop')).ok, true, 'released');
  await page.waitForFunction(() => window.hapsuit.state.teleop.estop === false, null, { timeout: 2000 });
});

// Cross-site WebSocket hijacking: a page of another site (evil.example, which the browser resolves
// to this host, so its own local-network checks let it through, as they would a DNS-rebinding
// site's) and a page of another port of this host (the same site: the browser sends it the run's
// cookie) open the dashboard's socket and try to release a latched e-stop. The server refuses both
// sockets before they open (it counts them) and the stop stays latched.
test('another page in the operator\'s browser cannot open the socket, and changes nothing', async () => {
  const dash = new URL(server.url);
  const hostile = createServer((req, res) => {
    res.writeHead(200, { 'content-type': 'text/html' });
    res.end(`<script>
      window.events = [];
      const ws = new WebSocket('ws://${dash.host}/ws');
      ws.onopen = () => { window.events.push('open'); ws.send(JSON.stringify({ type: 'command', name: 'release_estop' })); };
      ws.onmessage = (e) => window.events.push(e.data);
      ws.onclose = (e) => window.events.push('close ' + e.code);
    </script>`);
  });
  await new Promise((resolve) => hostile.listen(0, '127.0.0.1', resolve));
  try {
    assert.equal((await command('#estop')).ok, true);
    await page.waitForFunction(() => window.hapsuit.state.teleop.estop === true, null, { timeout: 2000 });
    const refusedBefore = (await state()).dashboard.refused.origin || 0;
    const origins = [`http://${EVIL_SITE}:${hostile.address().port}`, `http://${dash.hostname}:${hostile.address().port}`];
    for (const o of origins) {
      const other = await page.context().newPage();
      await other.goto(`${o}/`);
      await other.waitForFunction(() => window.events.some((e) => e.startsWith('close')), null, { timeout: 5000 });
      assert.deepEqual(await other.evaluate(() => window.events), ['close 1006'], `${o}: the socket never opened`);
      await other.close();
    }
    await page.waitForFunction((n) => (window.hapsuit.state.dashboard.refused.origin || 0) === n,
      refusedBefore + origins.length, { timeout: 5000 });
    assert.equal((await state()).teleop.estop, true, 'still latched');
  } finally {
    hostile.close();
  }
  // A browser without the run's cookie or token is not even given the page.
  const stranger = await browser.newContext();
  const response = await (await stranger.newPage()).goto(`${dash.origin}/`);
  assert.equal(response.status(), 403);
  await stranger.close();
  assert.equal((await command('#release-estop')).ok, true);
  await page.waitForFunction(() => window.hapsuit.state.teleop.estop === false, null, { timeout: 2000 });
});

test('a viewer\'s page watches without the operator\'s controls, and may stop but not release', async () => {
  const context = await browser.newContext({ viewport: { width: 1400, height: 860 } });
  const viewer = await context.newPage();
  viewer.on('pageerror', (e) => live.errors.push(`viewer: ${e.message}`));
  await viewer.goto(server.urls[1]);
  // Its page loads the robot's model first, as the operator's did (slow on a loaded machine).
  await viewer.waitForFunction(() => window.hapsuit.role === 'viewer' && window.hapsuit.frames > 1, null, { timeout: 30000 })
    .catch(async (e) => { throw new Error(`${e.message}: ${await viewer.textContent('#link-status')}, ${live.errors}`); });
  assert.equal(await viewer.textContent('#role'), 'view only (e-stop allowed)');
  for (const id of ['#engage-left', '#disengage-right', '#release-estop', '#cal-start', '#cal-load', '#rec-toggle']) {
    assert.equal(await viewer.isVisible(id), false, `${id} is not offered to a viewer`);
  }
  await page.waitForFunction(() => document.getElementById('access').textContent.startsWith('1 viewer'), null, { timeout: 5000 });
  assert.equal((await clickCommand(viewer, '#estop')).ok, true, 'a viewer may stop');
  await page.waitForFunction(() => window.hapsuit.state.teleop.estop === true, null, { timeout: 2000 });
  // What its page no longer offers, sent all the same: refused by the server, still latched.
  const n = await viewer.evaluate(() => window.hapsuit.replies.length);
  await viewer.evaluate(() => window.hapsuit.send('release_estop'));
  await viewer.waitForFunction((k) => window.hapsuit.replies.length > k, n, { timeout: 5000 });
  const reply = await viewer.evaluate(() => window.hapsuit.replies.at(-1));
  assert.deepEqual([reply.ok, reply.changed], [false, false]);
  assert.match(reply.message, /only watches/);
  await page.waitForTimeout(300);
  assert.equal((await state()).teleop.estop, true, 'still latched');
  await viewer.screenshot({ path: path.join(artefacts, 'dashboard-viewer.png') });
  await context.close();
  assert.equal((await command('#release-estop')).ok, true, 'the operator releases');
  await page.waitForFunction(() => window.hapsuit.state.teleop.estop === false, null, { timeout: 2000 });
});

test('a subject\'s calibration is saved and loaded from the page', async () => {
  const dir = path.join(out, 'calibrations');
  await page.fill('#cal-name', 'sim');
  const saved = await command('#cal-save');
  assert.equal(saved.ok, true, saved.message);
  const original = JSON.parse(readFileSync(path.join(dir, 'sim.json'), 'utf8'));
  await page.fill('#cal-name', 'nobody');
  const missing = await command('#cal-load');
  assert.equal(missing.ok, false);
  assert.match(missing.message, /no saved calibration/);
  await page.fill('#cal-name', '../etc');
  assert.match((await command('#cal-load')).message, /expected a name of letters/);
  await page.fill('#cal-name', 'sim');
  const loaded = await command('#cal-load');
  assert.equal(loaded.ok, true, loaded.message);
  await page.waitForFunction(() => window.hapsuit.state.calibration.stage === 'done', null, { timeout: 5000 });
  await page.fill('#cal-name', 'sim-copy');
  const copied = await command('#cal-save');
  assert.equal(copied.ok, true, copied.message);
  const copy = JSON.parse(readFileSync(path.join(dir, 'sim-copy.json'), 'utf8'));
  assert.equal(copy.format, 'hapsuit-calibration/1');
  assert.ok(Math.abs(copy.heading_rad - original.heading_rad) < 1e-12);
  for (const [name, q] of Object.entries(original.mountings)) {
    const dot = q.reduce((acc, v, k) => acc + v * copy.mountings[name][k], 0);
    assert.ok(Math.abs(Math.abs(dot) - 1) < 1e-9, `${name}: ${copy.mountings[name]} vs ${q}`);
  }
});

test('a recording starts, stops and is listed', async () => {
  const started = await command('#rec-toggle');
  assert.equal(started.ok, true, started.message);
  await page.waitForFunction(() => window.hapsuit.state.recording.active, null, { timeout: 5000 });
  assert.match(await page.textContent('#rec-path'), /recording to .*run-.*\.mcap/);
  await page.waitForTimeout(500);
  const stopped = await command('#rec-toggle');
  assert.equal(stopped.ok, true, stopped.message);
  const name = path.basename(stopped.message.replace(/^recorded /, ''));
  assert.ok(existsSync(path.join(out, 'recordings', name)), `${name} written`);
  await page.waitForFunction((n) => [...document.querySelectorAll('#rec-list li')].some((li) => li.textContent === n), name, { timeout: 5000 });
  assert.equal((await state()).recording.active, false);
});
