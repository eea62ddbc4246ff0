// Browser test of report.html: plans a program with the built CLI, opens the report from its file
// in headless Chromium (Debian's package, driven by playwright-core), and checks that every chart
// was drawn and that the page logged no error and asked for nothing over the network.
//
//   node tests/report/check_report.mjs --exmo build/exmo --program examples/ptp2-fig4.yaml \
//        --out build/report-test [--command plan|simulate] [--chromium /usr/bin/chromium]
//        [--screenshot report.png]
// With --command simulate the report also holds the closed loop: Fig. 6's three charts.
import { execFileSync } from 'node:child_process';
import { mkdirSync, rmSync, existsSync } from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, '..', '..', 'web', 'package.json'));
const { chromium } = require('playwright-core');

function options(argv) {
  const out = { chromium: '/usr/bin/chromium', command: 'plan' };
  for (let i = 2; i < argv.length; i += 2) {
    if (!argv[i].startsWith('--') || argv[i + 1] === undefined) throw new Error('bad argument ' + argv[i]);
    out[argv[i].slice(2)] = argv[i + 1];
  }
  for (const required of ['exmo', 'program', 'out']) {
    if (!out[required]) throw new Error('--' + required + ' is required');
  }
  return out;
}

const failures = [];
let checks = 0;
function check(condition, message) {
  checks += 1;
  if (!condition) failures.push(message);
  console.log((condition ? 'ok     ' : 'FAILED ') + message);
}

const args = options(process.argv);
rmSync(args.out, { recursive: true, force: true });
mkdirSync(args.out, { recursive: true });
execFileSync(args.exmo, [args.command, args.program, '--out', args.out], { stdio: 'inherit' });
const report = path.resolve(args.out, 'report.html');
check(existsSync(report), 'exmo ' + args.command + ' wrote ' + report);
const simulated = args.command === 'simulate';

const browser = await chromium.launch({
  executablePath: args.chromium,
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
  const errors = [];
  const requests = [];
  page.on('console', (message) => {
    if (message.type() === 'error') errors.push('console: ' + message.text());
  });
  page.on('pageerror', (error) => errors.push('page error: ' + error.message));
  page.on('request', (request) => {
    if (!request.url().startsWith('file:')) requests.push(request.url());
  });

  await page.goto(pathToFileURL(report).href, { waitUntil: 'load' });
  await page.waitForFunction(() => window.exmoReport && window.exmoReport.ready, null, { timeout: 30000 });

  const drawn = await page.evaluate(() => {
    const figures = [...document.querySelectorAll('figure.exmo-chart')];
    return {
      expected: window.exmoReport.charts,
      figures: figures.map((figure) => {
        const canvas = figure.querySelector('.uplot canvas');
        const title = figure.querySelector('.u-title');
        return {
          title: title ? title.textContent : '(untitled)',
          canvases: figure.querySelectorAll('.uplot canvas').length,
          width: canvas ? canvas.width : 0,
          height: canvas ? canvas.height : 0,
          // A drawn chart has pixels that are not transparent.
          inked: canvas ? (() => {
            const context = canvas.getContext('2d');
            const pixels = context.getImageData(0, 0, canvas.width, canvas.height).data;
            let count = 0;
            for (let i = 3; i < pixels.length; i += 4) if (pixels[i] > 0) count += 1;
            return count;
          })() : 0,
        };
      }),
      summary: document.querySelector('dl.summary') ? document.querySelector('dl.summary').textContent : '',
    };
  });

  const expected = simulated ? 10 : 7;
  check(drawn.expected === expected, 'the report builds ' + expected + ' charts (3 cylinder lengths, velocities, pump flow, ' +
    'cutting angle, x-y view' + (simulated ? ', 3 of Fig. 6' : '') + '), got ' + drawn.expected);
  if (simulated) {
    const fig6 = drawn.figures.filter((figure) => figure.title.includes('set point, actual, controller output'));
    check(fig6.length === 3, 'Fig. 6: one chart per cylinder, got ' + fig6.length);
  }
  check(drawn.figures.length === drawn.expected, 'one figure per chart: ' + drawn.figures.length);
  for (const figure of drawn.figures) {
    check(figure.canvases === 1 && figure.width > 0 && figure.height > 0,
      figure.title + ': one uPlot canvas, ' + figure.width + 'x' + figure.height);
    check(figure.inked > 1000, figure.title + ': drawn (' + figure.inked + ' inked pixels)');
  }
  check(drawn.summary.includes('ptp2') && drawn.summary.includes('eXact arm'), 'the header names the method and the machine');
  check(errors.length === 0, 'no console or page error' + (errors.length ? ': ' + errors.join(' | ') : ''));
  check(requests.length === 0, 'no network request' + (requests.length ? ': ' + requests.join(' ') : ''));

  if (args.screenshot) {
    await page.screenshot({ path: args.screenshot, fullPage: true });
    console.log('screenshot: ' + args.screenshot);
  }
} finally {
  await browser.close();
}

console.log(`${checks - failures.length} passed, ${failures.length} failed`);
process.exit(failures.length ? 1 : 0);
