// Browser test of the desk: starts the built `exmo serve` on a free port, drives the page in
// headless Chromium (Debian's package, through playwright-core) and checks what a user sees:
// three PTP1 points placed by clicking, planned, plotted and animated; simulated with a fault;
// an unreachable point's error next to its row; the CSV downloads' headers; and a plan by each of
// PTP2 (poses stored from the keyboard), teach-in (a recording driven by the keys), CPC and a
// trench cycle (one key edited, planned as `exmo plan` plans the program the desk downloads).
//
//   node tests/web/check_desk.mjs --exmo build/exmo --out build/web-test [--chromium /usr/bin/chromium] \
//     [--screenshot desk.png] [--screenshots DIR]
import { execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync, rmSync } from 'node:fs';
import path from 'node:path';
import { check, deskActions, finish, openDesk, options, serve, sourceDir } from './harness.mjs';

const args = options(process.argv);
rmSync(args.out, { recursive: true, force: true });
mkdirSync(args.out, { recursive: true });
const { server, url } = await serve(args.exmo);
check(url.startsWith('http://127.0.0.1:'), 'exmo serve printed its URL on 127.0.0.1: ' + url);

const { browser, page, errors, foreign } = await openDesk(args, url);
try {
  check(await page.locator('#machine option').count() >= 2, 'the machines are listed');
  check(await page.locator('#view .workspace').evaluate((p) => p.getAttribute('d').length > 100),
    'the reachable workspace is shaded');
  check(await page.locator('#view .fixture .cylinder').count() === 3, 'the fixture is drawn with its three cylinders');

  // The enum lists are the library's (GET /api/schema): every method listed, and offered but
  // grade, which the desk has no panel for yet (listed, not offered).
  const schema = await page.evaluate(() => fetch('/api/schema').then((r) => r.json()));
  const methods = await page.locator('#method option').evaluateAll((options) =>
    options.map((o) => ({ value: o.value, disabled: o.disabled })));
  check(JSON.stringify(methods.map((m) => m.value)) === JSON.stringify(schema.methods) &&
    methods.every((m) => m.disabled === (m.value === 'grade')),
    'the methods are the schema\'s, each offered but grade: ' + JSON.stringify(methods));

  const { clickAt, plan, fieldErrors } = deskActions(page);
  /** Types `text` into the field of program key `key` and leaves it. */
  const edit = async (key, text) => {
    await page.fill(`[data-key="${key}"]`, text);
    await page.press(`[data-key="${key}"]`, 'Tab');
  };
  /** The error shown under the field of program key `key`; '' when none is. */
  const errorUnder = async (key) => {
    const error = page.locator(`label:has([data-key="${key}"]) + p.field-error`);
    return (await error.count()) ? error.textContent() : '';
  };

  // ---- PTP1: three points by clicking ----
  const clicks = [[2.6, -0.3], [2.3, -0.9], [2.0, -1.0]];
  for (const [k, [x, y]] of clicks.entries()) {
    await clickAt(x, y);
    await page.waitForFunction((n) => document.querySelectorAll('table.nodes tbody tr[data-key]').length === n, k + 1);
  }
  check(await page.locator('table.nodes tbody tr[data-key]').count() === 3, 'three PTP1 nodal points placed by clicking');
  check(await page.locator('#view circle.node').count() === 3, 'three nodal points are drawn');
  const firstX = Number(await page.locator('[data-key="points[0].x"]').inputValue());
  check(Math.abs(firstX - 2.6) < 0.02, 'the first point is where it was clicked: x ' + firstX);
  await plan();
  const planErrors = await fieldErrors();
  check(planErrors.length === 0, 'the three points plan without an error ' + planErrors.join(' | '));
  await page.waitForSelector('figure.chart canvas', { timeout: 10000 });
  const inked = await page.evaluate(() => [...document.querySelectorAll('figure.chart')].map((figure) => {
    const canvas = figure.querySelector('canvas');
    const pixels = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height).data;
    let count = 0;
    for (let i = 3; i < pixels.length; i += 4) if (pixels[i] > 0) count += 1;
    return { id: figure.dataset.chart, count };
  }));
  check(inked.length === 4 && inked.every((chart) => chart.count > 500),
    'the set points, velocities, pump flow and cutting angle are plotted ' + JSON.stringify(inked));
  const toolPath = await page.locator('#view .tool-path').getAttribute('points');
  check(toolPath && toolPath.split(' ').length > 50, 'the tool path is drawn over the workspace');
  const duration = await page.locator('#scrub').evaluate((s) => Number(s.max));
  check(duration > 1, 'the plan lasts ' + duration + ' s');

  // The animation: play moves the fixture and the clock; scrubbing puts it anywhere.
  const bucketAt = () => page.locator('#view .fixture .body.bucket').getAttribute('points');
  const before = await bucketAt();
  await page.click('#play');
  await page.waitForTimeout(700);
  const playedTo = Number((await page.locator('#time').textContent()).replace(' s', ''));
  check(playedTo > 0.3, 'play runs the clock: ' + playedTo + ' s');
  check(await bucketAt() !== before, 'play moves the fixture along the path');
  await page.click('#play');
  const paused = await page.locator('#time').textContent();
  await page.waitForTimeout(300);
  check(await page.locator('#time').textContent() === paused, 'pause stops it at ' + paused);
  await page.locator('#scrub').evaluate((s, t) => { s.value = String(t); s.dispatchEvent(new Event('input')); }, duration);
  check(await page.locator('#time').textContent() === duration.toFixed(2) + ' s', 'scrubbing moves to the end');
  check(await bucketAt() !== before, 'the fixture is drawn at the scrubbed time');

  // The set points as CSV, with setpoints.csv's header.
  const [csv] = await Promise.all([page.waitForEvent('download'), page.click('#download-csv')]);
  const csvFile = path.join(args.out, 'setpoints.csv');
  await csv.saveAs(csvFile);
  const lines = readFileSync(csvFile, 'utf8').trim().split('\n');
  check(lines[0] === 't,boom,arm,bucket,boom_v,arm_v,bucket_v,boom_a,arm_a,bucket_a,boom_angle,arm_angle,' +
    'bucket_angle,x,y,phi,cutting_angle,pump_flow', 'the CSV has the set-point header: ' + lines[0]);
  check(lines.length === Math.round(duration / 0.01) + 2, 'the CSV has one row per sample: ' + (lines.length - 1));

  // Simulate with a fault: actual against set point for each cylinder, the valve commands, the
  // metrics and the fault among the events; the tracking table as CSV.
  await page.click('#add-fault');
  const faultKinds = await page.locator('fieldset.faults .fault select').first().locator('option').allTextContents();
  check(JSON.stringify(faultKinds) === JSON.stringify(schema.fault_kinds), 'the fault kinds are the schema\'s: ' + faultKinds.join(', '));
  await page.click('#simulate');
  await page.waitForFunction(() => !document.querySelector('#simulate').disabled);
  const simErrors = await fieldErrors();
  check(simErrors.length === 0, 'the plan simulates ' + simErrors.join(' | '));
  const simCharts = await page.locator('figure.chart').evaluateAll((figures) => figures.map((f) => f.dataset.chart));
  check(['tracking-boom', 'tracking-arm', 'tracking-bucket', 'commands'].every((id) => simCharts.includes(id)),
    'actual against set point and the controller outputs are plotted: ' + simCharts.join(', '));
  check((await page.locator('#summary').textContent()).includes('Tracking error rms'), 'the metrics are listed');
  const events = await page.locator('#events tbody tr').allTextContents();
  check(!(await page.locator('#events').isHidden()) && events.some((e) => e.includes('valve_stuck')),
    'the fault is among the events: ' + events.join(' | '));
  // A stop is said above the metrics; a run without one has no banner.
  const stopEvent = events.find((e) => /^[\d.]+\s*stop/.test(e));
  const banner = await page.locator('#run-banner').allTextContents();
  check(stopEvent ? banner.length === 1 && banner[0].startsWith('STOPPED at ') && banner[0].includes(' by controlled stop')
    : banner.length === 0, 'the stop banner matches the events (' + (stopEvent ?? 'no stop') + '): ' + banner.join(' | '));
  const actualPath = await page.locator('#view .actual-path').getAttribute('points');
  check(actualPath && actualPath.split(' ').length > 50, 'the simulated tool path is drawn over the planned one');
  const [tracking] = await Promise.all([page.waitForEvent('download'), page.click('#download-tracking')]);
  const trackingFile = path.join(args.out, 'tracking.csv');
  await tracking.saveAs(trackingFile);
  check(readFileSync(trackingFile, 'utf8').startsWith('t,boom_set,arm_set,bucket_set,boom,arm,bucket,boom_u,arm_u,bucket_u'),
    'the tracking CSV has tracking.csv\'s header');
  await page.click('fieldset.faults .fault button');

  // The keyboard moves the selected point on the picture: node 2, 10 cm left.
  await page.locator('#view').focus();
  await page.keyboard.press('Shift+ArrowLeft');
  const movedX = Number(await page.locator('[data-key="points[2].x"]').inputValue());
  check(Math.abs(movedX - 1.9) < 0.02, 'Shift+ArrowLeft moved the selected point to x ' + movedX);

  // An unreachable point: its error is shown in its row, and the point is marked.
  await page.fill('[data-key="points[1].x"]', '6');
  await page.press('[data-key="points[1].x"]', 'Tab');
  await plan();
  const rowError = page.locator('tr[data-key="points[1]"] + tr.field-error');
  check(await rowError.count() === 1, 'the unreachable point\'s error is shown next to its row');
  const rowText = (await rowError.count()) ? await rowError.textContent() : '';
  check(rowText.includes('node 1') && rowText.includes('out of reach'), 'it says which point and why: ' + rowText);
  check(await page.locator('#view circle.node.faulty').count() === 1, 'the faulty point is marked on the picture');
  check(await page.locator('#download-csv').isDisabled(), 'no CSV without a plan');

  // The program as YAML, and back: the downloaded file loads into the same table and plans.
  const [yamlDownload] = await Promise.all([page.waitForEvent('download'), page.click('#download-yaml')]);
  const yamlFile = path.join(args.out, 'program.yaml');
  await yamlDownload.saveAs(yamlFile);
  const yamlText = readFileSync(yamlFile, 'utf8');
  check(yamlText.includes('method: ptp1') && yamlText.includes('total_time'), 'the program downloads as YAML');
  await page.locator('#load').setInputFiles(path.join(sourceDir, 'examples', 'ptp1-fig1.yaml'));
  await page.waitForFunction(() => document.querySelectorAll('table.nodes tbody tr[data-key]').length === 8);
  check(await page.locator('[data-key="total_time"]').inputValue() === '22 s', 'examples/ptp1-fig1.yaml loads: 8 points, 22 s');
  await plan();
  check((await fieldErrors()).length === 0 && await page.locator('figure.chart').count() === 4,
    'the loaded program plans ' + (await fieldErrors()).join(' | '));
  // An infeasible total time: the server names its key, and the error goes under that field.
  await edit('total_time', '1 s');
  await plan();
  const timeText = await errorUnder('total_time');
  check(timeText.includes('total_time 1.000 s is shorter'), 'an infeasible total time\'s error is under its field: ' + timeText);
  check((await page.locator('#plan-error').isHidden()), 'and not under the Plan button');
  await page.locator('#load').setInputFiles(yamlFile);
  await page.waitForFunction(() => document.querySelectorAll('table.nodes tbody tr[data-key]').length === 3);
  check(await page.locator('[data-key="points[1].x"]').inputValue() === '6', 'the downloaded YAML loads back as it was');

  // ---- PTP2: poses stored from the keyboard ----
  await page.selectOption('#method', 'ptp2');
  const modes = await page.locator('[data-key="timing.mode"] option').allTextContents();
  check(JSON.stringify(modes) === JSON.stringify(schema.timing_modes), 'the timing modes are the schema\'s: ' + modes.join(', '));
  await page.locator('#view').focus();
  await page.click('#store');
  await page.keyboard.down('w');
  await page.waitForTimeout(600);
  await page.keyboard.up('w');
  await page.keyboard.down('q');
  await page.waitForTimeout(400);
  await page.keyboard.up('q');
  await page.waitForTimeout(400);
  await page.keyboard.press('Enter');
  // A gamepad (the Gamepad API, here a stand-in with the left stick pushed up) works the boom.
  const boomBefore = Number(await page.locator('#length-boom').textContent());
  await page.evaluate(() => {
    const pad = { axes: [0, -1, 0, 0], buttons: [], connected: true, id: 'test pad', index: 0 };
    navigator.getGamepads = () => [pad];
    window.dispatchEvent(new Event('gamepadconnected'));
  });
  await page.waitForTimeout(500);
  await page.evaluate(() => { navigator.getGamepads = () => []; });
  await page.waitForTimeout(300);
  const boomAfter = Number(await page.locator('#length-boom').textContent());
  check(boomAfter > boomBefore + 0.02, `the gamepad's left stick extended the boom: ${boomBefore} -> ${boomAfter}`);
  const stored = await page.locator('table.nodes tbody tr[data-key]').count();
  check(stored === 2, 'PTP2: two poses stored, the second after moving by keys: ' + stored);
  const arm = await page.locator('[data-key="points[1][1]"]').inputValue();
  const arm0 = await page.locator('[data-key="points[0][1]"]').inputValue();
  check(Number(arm) > Number(arm0) + 0.02, `the W key extended the arm cylinder: ${arm0} -> ${arm}`);
  await plan();
  check((await fieldErrors()).length === 0 && await page.locator('figure.chart').count() === 4,
    'PTP2 plans and plots ' + (await fieldErrors()).join(' | '));

  // ---- Teach-in: record while driving by keys, then replay decimated with the cycle closed ----
  await page.selectOption('#method', 'teach_in');
  await page.click('#record');
  await page.keyboard.down('s');
  await page.keyboard.down('e');
  await page.waitForTimeout(800);
  await page.keyboard.up('s');
  await page.keyboard.up('e');
  await page.waitForTimeout(500);
  await page.click('#record');
  await page.waitForFunction(() => document.querySelector('#recorded')?.textContent.includes('simulated drives'));
  const recorded = await page.locator('#recorded').textContent();
  check(Number(recorded.split(' ')[0]) > 100, 'teach-in recorded by the simulated drives: ' + recorded);
  check((await page.locator('#view .trail').getAttribute('points')).split(' ').length > 100,
    'the recorded tip path is drawn');
  await page.click('#replay');
  await page.waitForFunction(() => !document.querySelector('#plan').disabled);
  const teachErrors = await fieldErrors();
  check(teachErrors.length === 0 && await page.locator('figure.chart').count() === 4,
    'the recording replays as a plan ' + teachErrors.join(' | '));
  const summary = await page.locator('#summary').textContent();
  check(summary.includes('teach_in'), 'the summary names the method');
  await page.waitForTimeout(400);
  check(Number((await page.locator('#time').textContent()).replace(' s', '')) > 0.1, 'replay plays the reproduction');

  // ---- CPC: a line placed by two clicks ----
  await page.selectOption('#method', 'cpc');
  await clickAt(2.7, -1.157);
  await page.waitForFunction(() => document.querySelectorAll('table.nodes tbody tr[data-key]').length === 1);
  await clickAt(1.5, -1.157);
  await page.waitForFunction(() => document.querySelectorAll('table.nodes tbody tr[data-key]').length === 2);
  await plan();
  const cpcErrors = await fieldErrors();
  check(cpcErrors.length === 0 && await page.locator('figure.chart').count() === 4, 'CPC plans ' + cpcErrors.join(' | '));

  // ---- Cycle: a trench, one key edited, planned as `exmo plan` plans the program ----
  await page.selectOption('#method', 'cycle');
  check(await page.locator('[data-key="kind"]').inputValue() === 'trench' && await page.locator('[data-key="grade"]').count() === 0
    && await page.locator('[data-key="travel.distance"]').count() === 0, 'the cycle panel starts as a one-station trench, no grade, no travel');
  await plan();
  const cycleDuration = () => page.locator('#summary dd').nth(2).textContent().then((t) => Number(t.split(' ')[0]));
  const fourPasses = await cycleDuration();
  check((await fieldErrors()).length === 0 && (await page.locator('#summary dd').first().textContent()).startsWith('cycle on '),
    'the trench plans ' + (await fieldErrors()).join(' | '));
  // Two passes of 0.25 m instead of four of 0.15 m (the last one 0.05 m): a shorter cycle.
  await edit('depth_per_pass', '25 cm');
  await plan();
  const twoPasses = await cycleDuration();
  const cycleCharts = await page.locator('figure.chart').evaluateAll((figures) => figures.map((f) => f.dataset.chart));
  check((await fieldErrors()).length === 0 && cycleCharts.join() === 'setpoints,velocities,pump,cutting' && twoPasses < fourPasses,
    `with depth_per_pass 25 cm it plans shorter: ${fourPasses} s -> ${twoPasses} s, charts ${cycleCharts.join(', ')}`);
  check((await page.locator('#view .tool-path').getAttribute('points')).split(' ').length > 100, 'its tool path is on the picture');
  if (args.screenshots) {
    mkdirSync(args.screenshots, { recursive: true });
    await page.screenshot({ path: path.join(args.screenshots, 'desk-cycle.png'), fullPage: true });
  }
  const [cycleYaml] = await Promise.all([page.waitForEvent('download'), page.click('#download-yaml')]);
  const cycleFile = path.join(args.out, 'cycle.yaml');
  await cycleYaml.saveAs(cycleFile);
  const [cycleCsv] = await Promise.all([page.waitForEvent('download'), page.click('#download-csv')]);
  await cycleCsv.saveAs(path.join(args.out, 'cycle-setpoints.csv'));
  execFileSync(args.exmo, ['plan', cycleFile, '--out', path.join(args.out, 'cycle-cli')]);
  execFileSync(args.exmo, ['plan', path.join(sourceDir, 'examples', 'cycle-slope.yaml'), '--out', path.join(args.out, 'slope-cli')]);
  check(readFileSync(cycleFile, 'utf8').includes('depth_per_pass: 25 cm') &&
    readFileSync(path.join(args.out, 'cycle-setpoints.csv'), 'utf8') === readFileSync(path.join(args.out, 'cycle-cli', 'setpoints.csv'), 'utf8'),
    'the downloaded cycle program, planned by `exmo plan`, gives the set points the desk showed');
  // A slope asks for its grade; a second station for the travel.
  await page.selectOption('[data-key="kind"]', 'slope');
  await edit('stations', '2');
  check(await page.locator('[data-key="grade"]').count() === 1 && await page.locator('[data-key="travel.distance"]').count() === 1,
    'a slope shows its grade, two stations the travel');
  // A pass dragged away from the machine: the server names to_x, and the error goes under it.
  await edit('to_x', '3');
  await plan();
  const toText = await errorUnder('to_x');
  check(toText.includes('must be nearer the machine than from_x'), 'a to_x beyond from_x is refused under its field: ' + toText);
  // A cycle program loads into the panel, every key in its field, and plans as `exmo plan` does.
  await page.locator('#load').setInputFiles(path.join(sourceDir, 'examples', 'cycle-slope.yaml'));
  await page.waitForFunction(() => document.querySelector('[data-key="travel.distance"]')?.value === '1.5 m');
  check(await page.locator('[data-key="kind"]').inputValue() === 'slope' && await page.locator('[data-key="grade"]').inputValue() === '-1:3'
    && await page.locator('[data-key="stations"]').inputValue() === '2', 'examples/cycle-slope.yaml loads: a slope of grade -1:3 at 2 stations');
  await plan();
  const slope = JSON.parse(readFileSync(path.join(args.out, 'slope-cli', 'summary.json'), 'utf8'));
  check((await fieldErrors()).length === 0 && Math.abs(await cycleDuration() - slope.duration) < 1e-3,
    `and plans as exmo plan does: ${await cycleDuration()} s, the CLI ${slope.duration} s ` + (await fieldErrors()).join(' | '));

  // Another machine: its workspace and fixture are drawn to its own scale.
  const exactWorkspace = await page.locator('#view .workspace').getAttribute('d');
  await page.selectOption('#machine', 'mid20t');
  await page.waitForFunction((d) => document.querySelector('#view .workspace').getAttribute('d') !== d, exactWorkspace);
  const viewBox = await page.locator('#view').getAttribute('viewBox');
  check(Number(viewBox.split(' ')[2]) > 8, 'mid20t is drawn to its own, larger scale: viewBox ' + viewBox);

  if (args.screenshot) await page.screenshot({ path: args.screenshot, fullPage: true });
  check(errors.length === 0, 'the page logged no error ' + errors.join(' | '));
  check(foreign.length === 0, 'the page asked nothing of any other host ' + foreign.join(' '));
} finally {
  await browser.close();
  server.kill();
}

finish();
