// A skill run on the page (`hapsuit pbd run --dashboard`, issue 19): the page names the skill, its
// arm and places, and its phase as it goes; the engaged arm reads as driven by the skill, not the
// operator; the page's e-stop ends the run, and the page says so. Screenshot in
// web/test-artifacts/dashboard-skill.png.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { artefacts, clickCommand, openLiveDashboard } from './browser.mjs';

const TRANSPORT_S = '8';  // long enough to be seen and stopped in, however slow the machine
let live, page, out;

before(async () => {
  out = mkdtempSync(path.join(tmpdir(), 'hapsuit-skill-'));
  live = await openLiveDashboard(out, [TRANSPORT_S], { server: 'skill_server.py' });
  ({ page } = live);
});

after(async () => {
  if (live) await live.close();
  if (out) rmSync(out, { recursive: true, force: true });
  if (live) assert.deepEqual(live.errors, [], 'no errors on the page');
});

test('the page shows a skill run through its phases, and its e-stop ends the run', async () => {
  const phases = await page.evaluate(() => new Promise((resolve) => {
    const seen = [];
    const look = () => {
      const p = document.getElementById('skill').dataset.phase;
      if (p && seen.at(-1) !== p) seen.push(p);
      if (p === 'transport') resolve(seen); else requestAnimationFrame(look);
    };
    look();
  }));
  assert.deepEqual(phases.filter((p) => p !== 'starting'), ['approach', 'grasp', 'transport'], `phases shown: ${phases}`);
  const text = await page.textContent('#skill');
  assert.match(text, /^skill small-skill\.json, right arm, ball \(0\.75, -0\.45\) → \(0\.70, -0\.15\): transport, \d+\.\d s$/);
  assert.equal(await page.textContent('#arm-right'), 'engaged: the skill drives it');
  assert.match(await page.textContent('#arm-left'), /^holds/);
  const held = await page.evaluate(() => window.hapsuit.state.robot.objects.map((o) => o.held_by));
  assert.deepEqual(held, ['right'], 'the ball is carried');
  const reply = await clickCommand(page, '#estop');
  assert.equal(reply.ok, true, reply.message);
  await page.waitForFunction(() => document.getElementById('skill').dataset.phase === 'done', null, { timeout: 5000 });
  assert.match(await page.textContent('#skill'), /: stopped: emergency stop, \d+\.\d s$/);
  assert.equal(await page.getAttribute('#skill', 'class'), 'bad');
  assert.match(await page.textContent('#arm-right'), /^holds/);
  await page.screenshot({ path: path.join(artefacts, 'dashboard-skill.png') });
});
