// Debian's chromium through playwright-core (no browser download), headless, for the page tests.
import { spawn } from 'node:child_process';
import { mkdirSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

export async function launch(extraArgs = []) {
  return chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-quic',
      '--no-first-run', '--disable-component-update', '--disable-sync',
      '--use-gl=swiftshader', '--enable-unsafe-swiftshader', ...extraArgs],
  });
}

// Starts a server process that prints its URLs on its first line; resolves { url, urls, proc, stop }
// (`url` the first). The line is read whole: a URL carries a token, and a chunk may end mid-token.
async function startServer(cmd, args, opts) {
  const proc = spawn(cmd, args, { stdio: ['pipe', 'pipe', 'inherit'], ...opts });
  const urls = await new Promise((resolve, reject) => {
    let buf = '';
    const timer = setTimeout(() => reject(new Error(`${cmd} printed no URL in 60 s`)), 60000);
    proc.stdout.on('data', (d) => {
      buf += d;
      const line = buf.split('\n').length > 1 ? buf.split('\n')[0] : null;
      const found = line ? line.match(/http:\/\/\S+/g) : null;
      if (found) { clearTimeout(timer); resolve(found); }
    });
    proc.on('exit', (code) => reject(new Error(`${cmd} exited with ${code} before serving`)));
  });
  return { url: urls[0], urls, proc, stop: () => { proc.stdin.end(); proc.kill('SIGTERM'); } };
}

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
const python = path.resolve(process.env.HAPSUIT_PYTHON || path.join(root, '.venv', 'bin', 'python'));
export const artefacts = path.join(root, 'web', 'test-artifacts');

// The page against the real chain (tests/live_server.py OUT ...serverArgs; `server`: another of
// tests/'s servers with the same protocol, e.g. skill_server.py): the page is opened
// from the URL the server printed (it carries the run's token, and the cookie is set in the
// page's own context), and once it draws states the suit and the pipeline start. Resolves
// { server, browser, page, errors, close }; `errors` collects the page's uncaught errors;
// `server.urls[1]` is a viewer's URL.
export async function openLiveDashboard(out, serverArgs, { launchArgs = [], viewport = { width: 1400, height: 860 }, server: script = 'live_server.py' } = {}) {
  mkdirSync(artefacts, { recursive: true });
  const server = await startServer(python, [path.join(root, 'web', 'tests', script), out, ...serverArgs], { cwd: root });
  const browser = await launch(launchArgs);
  const page = await (await browser.newContext({ viewport })).newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(server.url);
  await page.waitForFunction(() => window.hapsuit && window.hapsuit.frames > 3, null, { timeout: 30000 })
    .catch((e) => { throw new Error(`page never drew a state (${errors.join('; ')}): ${e.message}`); });
  server.proc.stdin.write('start\n');  // the page is up: the suit and the pipeline (or the skill) start
  return { server, browser, page, errors, close: async () => { await browser.close(); server.stop(); } };
}

// Clicks a button and resolves the server's reply to the command it sent.
export async function clickCommand(page, selector) {
  const n = await page.evaluate(() => window.hapsuit.replies.length);
  await page.click(selector);
  await page.waitForFunction((k) => window.hapsuit.replies.length > k, n, { timeout: 5000 });
  return page.evaluate(() => window.hapsuit.replies.at(-1));
}
