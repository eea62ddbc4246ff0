// What the desk's browser tests share: their arguments, the checks they print, `exmo serve` on a
// free port, and headless Chromium (Debian's package, through playwright-core) on a page that
// records every error it logs and every request to another host.
import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
export const sourceDir = path.join(here, '..', '..');
const require = createRequire(path.join(sourceDir, 'web', 'package.json'));
const { chromium } = require('playwright-core');

/** `--name value` pairs; `exmo` and `out` are required. */
export function options(argv) {
  const out = { chromium: '/usr/bin/chromium' };
  for (let i = 2; i < argv.length; i += 2) {
    if (!argv[i].startsWith('--') || argv[i + 1] === undefined) throw new Error('bad argument ' + argv[i]);
    out[argv[i].slice(2)] = argv[i + 1];
  }
  for (const required of ['exmo', 'out']) if (!out[required]) throw new Error('--' + required + ' is required');
  return out;
}

export const failures = [];
export function check(condition, message) {
  if (!condition) failures.push(message);
  console.log((condition ? 'ok     ' : 'FAILED ') + message);
}

/** Starts `exmo serve --port 0` (with `env` added to the environment) and resolves with its URL,
 * from the line it prints. */
export function serve(exmo, env = {}) {
  const server = spawn(exmo, ['serve', '--port', '0'], { stdio: ['ignore', 'pipe', 'inherit'], env: { ...process.env, ...env } });
  // Not left behind when the test dies of an exception.
  process.on('exit', () => server.kill());
  return new Promise((resolve, reject) => {
    let printed = '';
    server.on('error', reject);
    server.on('exit', (code) => reject(new Error('exmo serve exited with ' + code)));
    server.stdout.on('data', (chunk) => {
      printed += chunk;
      const url = /http:\/\/[\d.]+:\d+\//.exec(printed);
      if (url) resolve({ server, url: url[0] });
    });
  });
}

/** Headless Chromium and a page on `url` whose logged errors land in `errors` (the answers with
 * an error status that a test provokes are logged by Chromium too, and are not counted) and
 * whose requests to any other host land in `foreign`. */
export async function openDesk(args, url, viewport = { width: 1400, height: 1000 }) {
  const browser = await chromium.launch({
    executablePath: args.chromium,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync'],
  });
  const context = await browser.newContext({ viewport, acceptDownloads: true });
  const page = await context.newPage();
  const errors = [];
  const foreign = [];
  page.on('console', (message) => {
    const provoked = /^Failed to load resource: the server responded with a status of 4\d\d/.test(message.text());
    if (message.type() === 'error' && !provoked) errors.push('console: ' + message.text());
  });
  page.on('pageerror', (error) => errors.push('page error: ' + error.message));
  page.on('request', (request) => {
    if (!request.url().startsWith(url) && !request.url().startsWith('blob:')) foreign.push(request.url());
  });
  await page.goto(url);
  // Under `make check`'s sanitizers, with the other tests running beside it on 2 cores, the
  // first load (machines, the workspace's shading, a first plan) was seen to take over 20 s.
  await page.waitForSelector('body[data-ready="true"]', { timeout: 60000 });
  return { browser, page, errors, foreign };
}

/** The page's helpers: where a machine-frame point is on the screen, a click there, a plan. */
export function deskActions(page) {
  const screen = (x, y) => page.evaluate(([x, y]) => {
    const world = document.querySelector('#view g');
    const point = new DOMPoint(x, y).matrixTransform(world.getScreenCTM());
    return { x: point.x, y: point.y };
  }, [x, y]);
  return {
    screen,
    clickAt: async (x, y) => {
      const p = await screen(x, y);
      await page.mouse.click(p.x, p.y);
    },
    plan: async () => {
      await page.click('#plan');
      await page.waitForFunction(() => !document.querySelector('#plan').disabled);
    },
    fieldErrors: () => page.locator('.field-error, #plan-error:not([hidden])').allTextContents(),
    nodeRows: () => page.locator('table.nodes tbody tr[data-key]').count(),
  };
}

/** Exits 1 when a check failed. */
export function finish() {
  if (failures.length) {
    console.error(`${failures.length} check(s) failed`);
    process.exit(1);
  }
}
