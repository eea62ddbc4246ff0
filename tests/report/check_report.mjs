// Browser test of report.html: plans a program with the built CLI, opens the report from its file
// in headless Chromium (Debian's package, driven by playwright-core), and checks that every chart
// was drawn and that the page logged no error and asked for nothing over the network.
//
//   node tests/report/check_report.mjs --exmo build/exmo --program examples/ptp2-fig4.yaml \
//        --out build/report-test [--command plan|simulate] [--chromium /usr/bin/chromium]
//        [--screenshot report.png] [--joints true] [--machine NAME] [--method NAME]
//        [--nodes N] [--arrows N] [--stretches eq7,supplement] [--fences N] [--shots DIR]
// With --command simulate the report also holds the closed loop: Fig. 6's three charts. With
// --joints true the program's machine is driven in joint angles; --machine names it. --nodes,
// --arrows and --stretches are the marks the program's report must draw: its nodal points, PTP1's
// velocity arrows, and the kinds of stretch marked on the time charts; --fences the program's
// fences, each drawn hatched with its closest approach marked. --shots saves the x–y
// view, the cutting angle and Fig. 6 as pictures there.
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
// A faulted simulation stops and exits 3, and still writes its report.
const faulted = args.fault !== undefined;
try {
  execFileSync(args.exmo, [args.command, args.program, '--out', args.out,
    ...(faulted ? ['--fault', args.fault] : [])], { stdio: 'inherit' });
} catch (error) {
  if (!faulted || error.status !== 3) throw error;
}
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
      run: document.querySelector('p.run') ? { text: document.querySelector('p.run').textContent,
        incomplete: document.querySelector('p.run').classList.contains('incomplete') } : null,
      marks: window.exmoReport.marks,
      data: JSON.parse(document.getElementById('exmo-report-data').textContent),
      mainWidth: document.getElementById('report').clientWidth,
      wide: figures.map((figure) => figure.clientWidth),
      legends: figures.map((figure) => [...figure.querySelectorAll('.u-legend .u-label')].map((label) => label.textContent)),
    };
  });

  // A machine driven in joint angles (--joints true) draws joint angles and no pump flow.
  const joints = args.joints === 'true';
  const expected = joints ? 6 : simulated ? 10 : 7;
  check(drawn.expected === expected, 'the report builds ' + expected + ' charts (3 ' +
    (joints ? 'joint angles, velocities, ' : 'cylinder lengths, velocities, pump flow, ') +
    'cutting angle, x-y view' + (simulated ? ', 3 of Fig. 6' : '') + '), got ' + drawn.expected);
  const angleCharts = drawn.figures.filter((figure) => figure.title.endsWith('joint angle'));
  check(angleCharts.length === (joints ? 3 : 0), 'joint-angle set-point charts: ' + angleCharts.length);
  if (simulated) {
    const fig6 = drawn.figures.map((figure, k) => ({ ...figure, k }))
      .filter((figure) => figure.title.includes('set point, actual, error, controller output'));
    check(fig6.length === 3, 'Fig. 6: one chart per cylinder, got ' + fig6.length);
    for (const figure of fig6) {
      check(drawn.wide[figure.k] >= 0.95 * drawn.mainWidth - 40,
        figure.title + ': full width (' + drawn.wide[figure.k] + ' of ' + drawn.mainWidth + ' px)');
      check(drawn.legends[figure.k].includes('error, mm'), figure.title + ': an error trace (legend: ' +
        drawn.legends[figure.k].join(', ') + ')');
    }
  }

  // The marks: every nodal point drawn, PTP1's arrows, the planned line, and a band per stretch
  // on every time chart. The counts come from the hooks that drew them; the expected ones from
  // the arguments, so that a report with no marks at all fails.
  const marks = drawn.marks;
  const nodes = drawn.data.marks.nodes[0].length;
  if (args.nodes !== undefined) {
    check(nodes === Number(args.nodes) && marks.nodes === nodes,
      'the x-y view draws the ' + args.nodes + ' nodal points (data ' + nodes + ', drawn ' + marks.nodes + ')');
    check(marks.plannedLine >= 2, 'the x-y view draws the planned line (' + marks.plannedLine + ' points)');
  }
  // A grade's design profile and existing ground, drawn from its marks (--design: the points of
  // the design's profile).
  check(marks.design === Number(args.design ?? 0) && (marks.existing > 0) === (args.design !== undefined),
    'the x-y view draws the design (' + marks.design + ' points, expected ' + (args.design ?? 0) +
    ') and the existing ground (' + marks.existing + ' points)');
  check(marks.arrows === Number(args.arrows ?? 0),
    'velocity arrows at the nodes: ' + marks.arrows + ', expected ' + (args.arrows ?? 0));
  const kinds = (args.stretches ?? '').split(',').filter(Boolean).sort();
  const stretches = drawn.data.marks.stretches;
  const kindOf = (what) => (what.startsWith('eq. (7)') ? 'eq7' : what.startsWith('slowed') ? 'slowed' : 'supplement');
  check(JSON.stringify([...new Set(stretches.map((s) => kindOf(s.what)))].sort()) === JSON.stringify(kinds),
    'the marked stretches are ' + (kinds.join(', ') || 'none') + ': ' + stretches.map((s) => s.what).join('; '));
  const timeCharts = drawn.figures.map((figure, k) => k).filter((k) => !drawn.figures[k].title.startsWith('Tool path') &&
    !drawn.figures[k].title.includes('set point, actual, error'));
  if (stretches.length) {
    for (const k of timeCharts) {
      const bands = marks.bands[k] ?? [];
      check(bands.length === stretches.length && bands.every((band) => band.x1 > band.x0),
        drawn.figures[k].title + ': a band per stretch (' + bands.length + ')');
    }
  }
  if (marks.cuttingAxis) {
    // The axis is fitted to the cut: narrower than the whole motion's cutting angles, and
    // holding every angle of the samples below the ground.
    const angles = drawn.data.series.cutting_angle_deg;
    const span = Math.max(...angles) - Math.min(...angles);
    const [low, high] = marks.cuttingAxis;
    check(high - low <= 1.2 * span + 4, 'the cutting-angle axis (' + low.toFixed(1) + ' to ' + high.toFixed(1) +
      ' deg) is no wider than the motion (' + span.toFixed(1) + ' deg) and its margins');
  }
  if (args.cut) {
    const [low, high] = marks.cuttingAxis ?? [NaN, NaN];
    const [from, to] = args.cut.split(',').map(Number);
    check(low <= from && to <= high && high - low < 2 * (to - from) + 10,
      'the cutting-angle axis shows the cut, ' + from + ' to ' + to + ' deg: ' + low + ' to ' + high);
  }
  // The fences: as many drawn as the program has, hatched where the hook says, each labelled and
  // its closest approach ringed in the fences' red, read back from the canvas's pixels.
  const fences = marks.fences;
  check(fences.length === Number(args.fences ?? 0) && fences.length === drawn.data.fences.length,
    'the x-y view draws ' + (args.fences ?? 0) + ' fences: ' + fences.map((f) => f.label).join('; '));
  const red = await page.evaluate((spots) => {
    const figure = [...document.querySelectorAll('figure.exmo-chart')].find((f) => f.querySelector('.u-title').textContent.startsWith('Tool path'));
    const context = figure.querySelector('.uplot canvas').getContext('2d');
    // How many of the pixels within `r` of the spot are the fences' red (#c62828, antialiased).
    return spots.map(({ x, y, r }) => {
      const pixels = context.getImageData(Math.round(x - r), Math.round(y - r), 2 * r + 1, 2 * r + 1).data;
      let count = 0;
      for (let i = 0; i < pixels.length; i += 4) if (pixels[i] > 150 && pixels[i + 1] < 110 && pixels[i + 2] < 110) count += 1;
      return count;
    });
  }, fences.flatMap((f) => [{ ...f.inside, r: 6 }, f.approach ? { ...f.approach, r: 8 } : { x: 0, y: 0, r: 0 }]));
  fences.forEach((fence, i) => {
    const approach = drawn.data.fences[i].approach;
    check(fence.label.startsWith('fences[' + i + '] (' + fence.type), fence.label + ': labelled by its index and type');
    check(red[2 * i] >= 6, fence.label + ': hatched beyond it (' + red[2 * i] + ' red pixels in the hatching)');
    check(approach && fence.approach && fence.approach.text.startsWith('fences[' + i + ']: ' + approach.part + ' ' +
      approach.clearance.toFixed(3) + ' m') && red[2 * i + 1] >= 10,
    fence.label + ': its closest approach ringed (' + red[2 * i + 1] + ' red pixels) and labelled: ' +
      (fence.approach && fence.approach.text));
  });
  check(drawn.figures.length === drawn.expected, 'one figure per chart: ' + drawn.figures.length);
  for (const figure of drawn.figures) {
    check(figure.canvases === 1 && figure.width > 0 && figure.height > 0,
      figure.title + ': one uPlot canvas, ' + figure.width + 'x' + figure.height);
    check(figure.inked > 1000, figure.title + ': drawn (' + figure.inked + ' inked pixels)');
  }
  if (simulated) {
    // The outcome is said above the summary: a stop, with its time and cause, and the time after
    // it greyed on Fig. 6; or a run through.
    const m = drawn.data.simulation.metrics;
    if (faulted) {
      check(m.stopped && drawn.run && drawn.run.incomplete && drawn.run.text.startsWith('STOPPED at ' + m.stop_time.toFixed(3) + ' s') &&
        drawn.run.text.includes('by controlled stop ('), 'the header says STOPPED first: ' + (drawn.run && drawn.run.text));
      check(marks.greyedAfter === m.stop_time, 'Fig. 6 greys the time after the stop at ' + m.stop_time + ' s (' + marks.greyedAfter + ')');
    } else {
      check(drawn.run && !drawn.run.incomplete && drawn.run.text.includes('ran through'), 'the header says the run went through: ' +
        (drawn.run && drawn.run.text));
      check(marks.greyedAfter === undefined, 'nothing is greyed in a run with no stop');
    }
  }
  const machineName = args.machine || 'eXact arm';
  const method = args.method || 'ptp2';
  check(drawn.summary.includes(method) && drawn.summary.includes(machineName), 'the header names the method and the machine');
  check(errors.length === 0, 'no console or page error' + (errors.length ? ': ' + errors.join(' | ') : ''));
  check(requests.length === 0, 'no network request' + (requests.length ? ': ' + requests.join(' ') : ''));

  if (args.screenshot) {
    await page.screenshot({ path: args.screenshot, fullPage: true });
    console.log('screenshot: ' + args.screenshot);
  }
  if (args.shots) {
    mkdirSync(args.shots, { recursive: true });
    const figures = await page.$$('figure.exmo-chart');
    for (const [k, figure] of figures.entries()) {
      const title = drawn.figures[k].title;
      const name = title.startsWith('Tool path') ? 'xy' : title === 'Cutting angle' ? 'cutting-angle'
        : title.startsWith('boom cylinder: set point') ? 'fig6-boom' : null;
      if (!name) continue;
      const file = path.join(args.shots, name + '.png');
      await figure.screenshot({ path: file });
      console.log('screenshot: ' + file);
    }
  }
} finally {
  await browser.close();
}

console.log(`${checks - failures.length} passed, ${failures.length} failed`);
process.exit(failures.length ? 1 : 0);
