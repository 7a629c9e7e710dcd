// A refused pose and its retry in the browser: the same chain as dashboard.test.mjs, with a misfit
// limit (0.01°) no real pose meets, so the live calibration refuses; the page names the sensor and
// the pose, and Retry redoes that pose alone. Screenshot in web/test-artifacts/dashboard-retry.png.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { mkdirSync, mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { fileURLToPath } from 'node:url';
import path from 'node:path';
import { launch, startServer } from './browser.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, '..', '..');
const python = path.resolve(process.env.HAPSUIT_PYTHON || path.join(root, '.venv', 'bin', 'python'));
const artefacts = path.join(root, 'web', 'test-artifacts');
const CLOCK_SCALE = '1.5';
const MAX_POSE_MISFIT_DEG = '0.01';
let server, browser, page, out;
const errors = [];

before(async () => {
  mkdirSync(artefacts, { recursive: true });
  out = mkdtempSync(path.join(tmpdir(), 'hapsuit-retry-'));
  server = await startServer(spawn, python, [path.join(here, 'live_server.py'), out, CLOCK_SCALE, MAX_POSE_MISFIT_DEG], { cwd: root });
  browser = await launch();
  page = await browser.newPage({ viewport: { width: 1400, height: 860 } });
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(server.url);
  await page.waitForFunction(() => window.hapsuit && window.hapsuit.frames > 3, null, { timeout: 30000 });
  server.proc.stdin.write('start\n');
});

after(async () => {
  if (browser) await browser.close();
  if (server) server.stop();
  if (out) rmSync(out, { recursive: true, force: true });
  assert.deepEqual(errors, [], 'no errors on the page');
});

test('a refused pose is named on the page, and Retry redoes that pose alone', async () => {
  await page.waitForFunction(() => document.getElementById('cal-stage').dataset.stage === 'refused', null, { timeout: 70000 });
  const { message } = await page.evaluate(() => window.hapsuit.state.calibration);
  const m = message.match(/^(\w+): the ([NTF])-pose differs from the [NTF]- and [NTF]-poses by \d+° \(limit 0°\)/);
  assert.ok(m, `refusal message: ${message}`);
  assert.ok((await page.textContent('#cal-stage')).includes(message));
  assert.equal(await page.getAttribute('#cal-stage', 'class'), 'bad');
  assert.equal(await page.isDisabled('#cal-retry'), false);
  const n = await page.evaluate(() => window.hapsuit.replies.length);
  await page.click('#cal-retry');
  await page.waitForFunction((k) => window.hapsuit.replies.length > k, n, { timeout: 5000 });
  const reply = await page.evaluate(() => window.hapsuit.replies.at(-1));
  assert.equal(reply.ok, true, reply.message);
  assert.match(reply.message, new RegExp(`redo the ${m[2]}-pose`));
  await page.waitForFunction((p) => document.getElementById('cal-stage').dataset.stage === p, m[2].toLowerCase(), { timeout: 5000 });
  assert.match(await page.textContent('#cal-stage'), new RegExp(`^${m[2]}-pose — .* s: hold the ${m[2]}-pose still`));
  await page.screenshot({ path: path.join(artefacts, 'dashboard-retry.png') });
});
