// Browser test of what the desk shows about its own state (issue 17) and of the desk on a machine
// imported from URDF (issue 15): busy while planning and cancellable, results marked stale after
// an edit, errors beside their input without the program's file prefix, a stopped server said
// plainly, a machine switch that clears what no longer fits, zoom and pan, no horizontal scroll
// at 800 px, an imported (joint) machine drawn, labelled in rad and planned without a pump, and
// a program's fences drawn, the one a refused plan crosses in red with its message.
//
//   node tests/web/check_desk_states.mjs --exmo build/exmo --out build/web-states-test \
//     [--chromium /usr/bin/chromium] [--screenshots DIR]
import { execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync, rmSync } from 'node:fs';
import path from 'node:path';
import { check, deskActions, finish, openDesk, options, serve, sourceDir } from './harness.mjs';

const args = options(process.argv);
rmSync(args.out, { recursive: true, force: true });
const machines = path.join(args.out, 'machines');
mkdirSync(machines, { recursive: true });
// A machine imported from URDF as a user would, made visible to `serve` by EXMO_MACHINES_DIR.
execFileSync(args.exmo, ['machine', 'import-urdf', path.join(sourceDir, 'examples', 'urdf', 'excavator.urdf'),
  '--max-acceleration', '0.8,1.0,1.5', '--out', path.join(machines, 'imported.yaml')]);
const { server, url } = await serve(args.exmo, { EXMO_MACHINES_DIR: machines });
const shots = args.screenshots;
if (shots) mkdirSync(shots, { recursive: true });
const shoot = async (page, name) => { if (shots) await page.screenshot({ path: path.join(shots, name), fullPage: true }); };

const { browser, page, errors, foreign } = await openDesk(args, url);
try {
  const { clickAt, plan, fieldErrors, nodeRows, screen } = deskActions(page);
  /** Waits until the fixture moved by the levers is at rest (they brake within the acceleration
   * limits): the pose under the picture no longer changes. */
  const atRest = async () => {
    for (let last = '', k = 0; k < 40; ++k) {
      await page.waitForTimeout(300);
      const now = await page.locator('#hint').textContent();
      if (now === last) return;
      last = now;
    }
  };
  const stale = () => page.evaluate(() => document.body.dataset.stale === 'true' && !document.querySelector('#stale').hidden);

  // ---- The picture: axes in metres, a scale, a legend ----
  const ticks = await page.locator('#view .axes .tick-label').allTextContents();
  check(ticks.includes('0') && ticks.some((t) => Number(t) >= 2), 'the axes are labelled in metres: ' + ticks.join(' '));
  check((await page.locator('#view .axes .axis-label').allTextContents()).join() === 'x [m],y [m]', 'the axes are named x [m] and y [m]');
  check(/^\d+(\.\d+)? m$/.test(await page.locator('#view .scale-label').textContent()), 'a scale bar says its length');
  check(await page.locator('#legend li').count() >= 5, 'a legend explains the colours');

  // ---- PTP1: three clicked points, numbered on the picture, planned ----
  for (const [k, [x, y]] of [[2.6, -0.3], [2.3, -0.9], [2.0, -1.0]].entries()) {
    await clickAt(x, y);
    await page.waitForFunction((n) => document.querySelectorAll('table.nodes tbody tr[data-key]').length === n, k + 1);
  }
  check(JSON.stringify(await page.locator('#view .node-number').allTextContents()) === '["0","1","2"]',
    'the nodal points are numbered on the picture as in the table');
  const angles = await page.locator('[data-key$=".heading"], [data-key$=".cutting_angle"]').evaluateAll((inputs) =>
    inputs.map((input) => Number(input.value)));
  check(angles.every((a) => a > -Math.PI && a <= Math.PI), 'the filled-in angles are within (−π, π]: ' + angles.join(', '));
  await plan();
  check((await fieldErrors()).length === 0 && !(await stale()), 'the points plan, and the results are not stale');
  const cutting = await page.locator('figure.chart[data-chart="cutting"] .u-title').textContent();
  check(cutting === 'Cutting angle [rad]', `the cutting angle is charted in rad, as it is typed: ${cutting}`);

  // ---- Stale after any edit, until planned again ----
  await page.fill('[data-key="points[2].speed"]', '0.1');
  await page.press('[data-key="points[2].speed"]', 'Tab');
  check(await stale(), 'editing a field marks the results stale');
  await shoot(page, 'desk-stale.png');
  await plan();
  check(!(await stale()), 'planning again clears the mark');
  const node = await screen(2.3, -0.9);
  await page.mouse.move(node.x, node.y);
  await page.mouse.down();
  await page.mouse.move(node.x - 20, node.y + 10, { steps: 4 });
  await page.mouse.up();
  check(await stale(), 'dragging a nodal point marks the results stale');
  await plan();

  // ---- Busy while the server works, and cancellable: the answer is held back for 3 s ----
  // (The cancelled request is gone by then: continuing it fails, as it should.)
  await page.route('**/api/plan', async (route) => {
    await new Promise((r) => setTimeout(r, 3000));
    await route.continue().catch(() => {});
  });
  await page.fill('[data-key="points[2].speed"]', '0.05');
  await page.press('[data-key="points[2].speed"]', 'Tab');
  await page.click('#plan');
  await page.waitForTimeout(400);
  const busyText = await page.locator('#busy-text').textContent();
  check(await page.locator('#busy').isVisible() && busyText.startsWith('Planning'), 'a busy indicator shows while planning: ' + busyText);
  check(await page.locator('#plan').isDisabled(), 'Plan waits meanwhile');
  await shoot(page, 'desk-busy.png');
  await page.click('#cancel');
  await page.waitForFunction(() => !document.querySelector('#plan').disabled);
  check(await page.locator('#busy').isHidden(), 'Cancel stops waiting at once');
  check((await page.locator('#plan-error').textContent()).includes('cancelled') && await stale() &&
    await page.locator('figure.chart').count() === 4, 'the last plan stays on screen, marked stale, and the page says it was cancelled');
  await page.unroute('**/api/plan');

  // ---- A stopped server is said plainly ----
  await page.route('**/api/plan', (route) => route.abort('connectionrefused'));
  await plan();
  const unreachable = await page.locator('#plan-error').textContent();
  check(unreachable.startsWith('server unreachable'), 'a server that does not answer is "server unreachable": ' + unreachable);
  await page.unroute('**/api/plan');

  // ---- Errors beside their key, without the program's file prefix or a repetition ----
  await page.fill('[data-key="points[1].x"]', '6');
  await page.press('[data-key="points[1].x"]', 'Tab');
  await plan();
  const rowError = page.locator('tr[data-key="points[1]"] + tr.field-error');
  const rowText = (await rowError.count()) ? await rowError.textContent() : '';
  const phrases = rowText.split(': ');
  check(/^node 1 at \(6, -[\d.]+\) m: out of reach: the bucket pin/.test(rowText) &&
    phrases.every((p, k) => k === 0 || !phrases[k - 1].endsWith(p)),
    'the unreachable point\'s error is in its row, with no "program:1:" and nothing said twice: ' + rowText);
  await shoot(page, 'desk-error.png');

  // ---- Zoom and pan; Fit brings the out-of-reach point back into view ----
  const viewBox = async () => (await page.locator('#view').getAttribute('viewBox')).split(' ').map(Number);
  const home = await viewBox();
  await page.click('#zoom-in');
  const zoomed = await viewBox();
  check(zoomed[2] < 0.9 * home[2], `+ zooms in: width ${home[2].toFixed(2)} -> ${zoomed[2].toFixed(2)} m`);
  const centre = await screen(1.5, 0);
  await page.mouse.move(centre.x, centre.y);
  await page.mouse.wheel(0, 400);
  const wheeled = await viewBox();
  check(wheeled[2] > zoomed[2] * 1.3, `the wheel zooms out: ${zoomed[2].toFixed(2)} -> ${wheeled[2].toFixed(2)} m`);
  await page.keyboard.down('Shift');
  await page.mouse.move(centre.x, centre.y);
  await page.mouse.down();
  await page.mouse.move(centre.x + 100, centre.y, { steps: 5 });
  await page.mouse.up();
  await page.keyboard.up('Shift');
  const panned = await viewBox();
  check(panned[0] < wheeled[0] - 0.1 && await nodeRows() === 3, `Shift-drag pans (x from ${wheeled[0].toFixed(2)} to ${panned[0].toFixed(2)}) and adds no point`);
  await page.click('#zoom-fit');
  const fitted = await viewBox();
  check(fitted[0] + fitted[2] > 6, 'Fit shows the point at x = 6 m too: viewBox ' + fitted.map((v) => v.toFixed(2)).join(' '));
  const far = await page.locator('#view circle.node[data-index="1"]').boundingBox();
  const frame = await page.locator('#view').boundingBox();
  check(far && far.x >= frame.x && far.x + far.width <= frame.x + frame.width, 'the out-of-reach point is on the picture');
  await shoot(page, 'desk-zoom-fit.png');

  // ---- No horizontal scroll at 800 px, charts resized to the page ----
  await page.fill('[data-key="points[1].x"]', '2.3');
  await page.press('[data-key="points[1].x"]', 'Tab');
  await plan();
  await page.setViewportSize({ width: 800, height: 1000 });
  await page.waitForTimeout(300);
  const widths = await page.evaluate(() => ({ page: document.documentElement.scrollWidth, window: window.innerWidth,
    charts: [...document.querySelectorAll('figure.chart .uplot')].map((c) => c.getBoundingClientRect().right) }));
  check(widths.page <= widths.window, `no horizontal scroll at 800 px: the page is ${widths.page} px wide`);
  check(widths.charts.length === 4 && widths.charts.every((right) => right <= widths.window),
    'the charts fit the narrow page: right edges ' + widths.charts.map(Math.round).join(', '));
  await shoot(page, 'desk-800px.png');
  await page.setViewportSize({ width: 1400, height: 1000 });

  // ---- A machine switch clears the points and the total time made for the other machine ----
  await page.fill('[data-key="total_time"]', '31 s');
  await page.press('[data-key="total_time"]', 'Tab');
  await page.selectOption('#machine', 'mid20t');
  await page.waitForFunction(() => document.querySelectorAll('table.nodes tbody tr[data-key]').length === 0);
  check(await page.locator('[data-key="total_time"]').inputValue() === 'min' && await page.locator('#view circle.node').count() === 0,
    'switching to mid20t clears the nodal points and sets the total time back');
  check((await page.locator('#machine-note').textContent()).includes('Machine changed from'), 'and says so');
  check(await page.locator('figure.chart').count() === 0 && !(await stale()), 'the old machine\'s plan is gone');

  // ---- An imported (joint) machine ----
  const mid20tWorkspace = await page.locator('#view .workspace').getAttribute('d');
  await page.selectOption('#machine', 'imported');
  await page.waitForFunction((d) => document.querySelector('#view .workspace').getAttribute('d') !== d, mid20tWorkspace);
  check((await page.locator('#view .workspace').getAttribute('d')).length > 100, 'the imported machine\'s workspace is shaded');
  check(await page.locator('#simulate').isDisabled(), 'Simulate is off: an imported machine has no hydraulic plant');
  await page.selectOption('#method', 'ptp2');
  const labels = await page.locator('.cylinders label').allTextContents();
  check(labels.length === 3 && ['boom_joint [rad]', 'arm_joint [rad]', 'bucket_joint [rad]'].every((l, i) => labels[i].startsWith(l)),
    'the hand levers move the URDF\'s joints, in rad: ' + labels.join(' | '));
  await page.click('#store');
  await page.locator('#view').focus();
  await page.keyboard.down('w');
  await page.waitForTimeout(700);
  await page.keyboard.up('w');
  // The pose is stored once the fixture is at rest.
  await atRest();
  await page.keyboard.press('Enter');
  check(await nodeRows() === 2, 'two joint poses stored');
  const headers = await page.locator('table.nodes th').allTextContents();
  check(['boom_joint [rad]', 'arm_joint [rad]', 'bucket_joint [rad]'].every((h) => headers.includes(h)),
    'the pose table names the URDF\'s joints, in rad: ' + headers.join(' '));
  // The pose table holds the URDF's joint positions q, as `exmo fk --joints` takes them: the
  // fixture the desk drew there (its tip, in the hint) is the CLI's, and q lies in the URDF's limits.
  const shown = JSON.parse(execFileSync(args.exmo, ['machine', 'show', path.join(machines, 'imported.yaml'), '--json'], { encoding: 'utf8' }));
  const q = await page.locator('table.nodes tbody tr[data-key="points[1]"] input').evaluateAll((inputs) => inputs.map((i) => Number(i.value)));
  const inLimits = ['boom', 'arm', 'bucket'].every((d, i) => q[i] >= shown.joints[d].urdf_min && q[i] <= shown.joints[d].urdf_max);
  const fk = JSON.parse(execFileSync(args.exmo, ['fk', '--machine', path.join(machines, 'imported.yaml'), '--joints', q.join(','), '--json'],
    { encoding: 'utf8' }));
  const hint = await page.locator('#hint').textContent();
  const [x, y] = /tip x (\S+) m, y (\S+) m/.exec(hint).slice(1).map(Number);
  check(inLimits && fk.joint_values === 'urdf' && Math.hypot(x - fk.tip[0], y - fk.tip[1]) < 0.002,
    `the stored pose ${q.join(', ')} is in URDF joint positions: the desk drew the fixture where \`exmo fk\` puts it (${hint})`);
  // Enter on the focused Plan button plans; it stores no pose.
  await page.focus('#plan');
  await page.keyboard.press('Enter');
  await page.waitForFunction(() => document.querySelectorAll('figure.chart').length > 0 && !document.querySelector('#plan').disabled);
  check(await nodeRows() === 2, 'Enter on the focused Plan button plans, and stores no pose');
  const planErrors = await fieldErrors();
  const charts = await page.locator('figure.chart').evaluateAll((figures) => figures.map((f) => f.dataset.chart));
  check(planErrors.length === 0 && charts.join() === 'setpoints,velocities,cutting', 'the joint plan charts set points, velocities ' +
    'and the cutting angle, no pump: ' + charts.join(', ') + ' ' + planErrors.join(' | '));
  const titles = await page.locator('figure.chart .u-title').allTextContents();
  check(titles.join() === 'Joint set points [rad],Joint velocities [rad/s],Cutting angle [rad]',
    'its charts are in rad and rad/s: ' + titles.join(', '));
  const summary = await page.locator('#summary').textContent();
  check(summary.includes('rad/s') && summary.includes('arm_joint') && !summary.includes('pump'),
    'its summary gives the URDF joints\' speeds in rad/s and no pump flow: ' + summary);
  await shoot(page, 'desk-imported.png');
  // Teach-in on it: the motion on screen, in q, goes into the program in θ, as the library reads
  // a recording in joints (sent as q, the arm's q would lie outside its θ limits).
  await page.selectOption('#method', 'teach_in');
  await page.click('#record');
  await page.keyboard.down('s');
  await page.waitForTimeout(600);
  await page.keyboard.up('s');
  await atRest();
  await page.click('#record');
  await page.waitForFunction(() => document.querySelector('#recorded')?.textContent.includes('as moved on screen'));
  await page.click('#replay');
  await page.waitForFunction(() => !document.querySelector('#plan').disabled);
  const teachErrors = await fieldErrors();
  check(teachErrors.length === 0 && await page.locator('figure.chart').count() === 3 &&
    (await page.locator('#summary dd').first().textContent()).startsWith('teach_in'),
    'a recording made on screen on the imported machine replays ' + teachErrors.join(' | '));

  // ---- Files: a recording as Excel saves it loads; a file that does not load is forgotten ----
  await page.selectOption('#machine', 'exact');
  await page.waitForFunction(() => !document.querySelector('#simulate').disabled);
  const plain = readFileSync(path.join(sourceDir, 'examples', 'teach-in-cycle.csv'), 'utf8').trim().split('\n');
  const excel = '\uFEFF' + plain.map((line, k) => (k === 0 ? line.split(',').map((h) => `"${h}"`).join(',')
    : line.split(',').join(', '))).join('\r\n') + '\r\n';
  await page.locator('#load').setInputFiles({ name: 'excel.csv', mimeType: 'text/csv', buffer: Buffer.from(excel) });
  await page.waitForFunction(() => document.querySelector('#recorded')?.textContent.includes('samples recorded'));
  const samples = Number((await page.locator('#recorded').textContent()).split(' ')[0]);
  check(samples === plain.length - 1, `a recording saved by Excel (BOM, quoted header, CRLF) loads: ${samples} samples`);
  await page.locator('#load').setInputFiles({ name: 'spline.yaml', mimeType: 'application/yaml', buffer: Buffer.from('method: spline\n') });
  await page.waitForSelector('label.file + p.field-error');
  check(await page.locator('#load').inputValue() === '', 'a program that does not load is named in its error, and the file input forgets it: ' +
    await page.locator('label.file + p.field-error').textContent());

  // ---- Fences (docs/fences.md): drawn hatched; the one a refused plan crosses red, its message beside it ----
  const fenced = readFileSync(path.join(sourceDir, 'examples', 'ptp2-fences.yaml'), 'utf8');
  await page.locator('#load').setInputFiles({ name: 'fenced.yaml', mimeType: 'application/yaml', buffer: Buffer.from(fenced) });
  await page.waitForFunction(() => document.querySelectorAll('#view g.fence').length === 3);
  const fences = () => page.evaluate(() => [...document.querySelectorAll('#view g.fence')].map((group) => {
    const area = group.querySelector('.fence-area').getBoundingClientRect();
    return { cls: group.getAttribute('class'), fill: group.querySelector('.fence-area').getAttribute('fill'),
      area: { top: area.top, bottom: area.bottom, left: area.left, right: area.right } };
  }));
  const fenceLabels = () => page.locator('#view .fence-label').allTextContents();
  const drawnFences = await fences();
  check(JSON.stringify(drawnFences.map((f) => f.cls)) === JSON.stringify(['fence ceiling', 'fence front_wall', 'fence zone']) &&
    drawnFences.every((f) => f.fill === 'url(#fence-hatch)') &&
    JSON.stringify(await fenceLabels()) === JSON.stringify(['fences[0]', 'fences[1]', 'fences[2]']),
  'a program\'s fences are drawn hatched and labelled: ' + drawnFences.map((f) => f.cls + ' ' + f.fill).join(', '));
  // Where the program puts them: the ceiling's band above y = 0.8 m, the wall's beyond x = 3 m, the zone's corners.
  const [ceilingAt, wallAt, zoneLow, zoneHigh] = await Promise.all([screen(2, 0.8), screen(3, 0), screen(1.9, -1.5), screen(2.3, -1.3)]);
  const near = (a, b) => Math.abs(a - b) < 1.5;
  check(near(drawnFences[0].area.bottom, ceilingAt.y) && drawnFences[0].area.top < ceilingAt.y - 5 &&
    near(drawnFences[1].area.left, wallAt.x) && drawnFences[1].area.right > wallAt.x + 5 &&
    near(drawnFences[2].area.left, zoneLow.x) && near(drawnFences[2].area.bottom, zoneLow.y) &&
    near(drawnFences[2].area.right, zoneHigh.x) && near(drawnFences[2].area.top, zoneHigh.y),
  'each is drawn where the program puts it, hatched beyond its line');
  await plan();
  check((await fieldErrors()).length === 0 && await page.locator('#view g.fence.crossed').count() === 0,
    'a plan that crosses no fence marks none ' + (await fieldErrors()).join(' | '));
  // Each fence's closest approach ringed, labelled with the part and clearance the server's summary gives.
  const approaches = await page.locator('#view .fence-approach-label').allTextContents();
  check(await page.locator('#view circle.fence-approach').count() === 3 && approaches.length === 3 &&
    approaches.every((text, i) => text.startsWith(`fences[${i}]: `)) && approaches[0].startsWith('fences[0]: arm_pin 0.390 m'),
  'and rings each one\'s closest approach: ' + approaches.join('; '));
  await shoot(page, 'desk-fences.png');
  // The zone moved onto the path of the teeth (y = -1.1 m): the plan is refused for crossing it.
  await page.locator('#load').setInputFiles({ name: 'crossed.yaml', mimeType: 'application/yaml',
    buffer: Buffer.from(fenced.replace('[[1.9, -1.5], [2.3, -1.5], [2.3, -1.3], [1.9, -1.3]]', '[[1.9, -1.2], [2.3, -1.2], [2.3, -1.0], [1.9, -1.0]]')) });
  await page.waitForFunction(() => document.querySelector('#view g.fence.zone polygon')?.getAttribute('points').includes('-1.0000'));
  await plan();
  const refusal = (await fieldErrors()).join(' | ');
  const crossed = await fences();
  // The message as drawn, its lines joined.
  const message = (await page.locator('#view .fence-message tspan').allTextContents()).join(' ');
  check(refusal.startsWith('ptp2: fences[2] (zone') && crossed[2].cls === 'fence zone crossed' &&
    crossed[2].fill === 'url(#fence-hatch-crossed)' && crossed.filter((f) => f.cls.includes('crossed')).length === 1,
  'a plan refused for crossing fences[2] marks it red: ' + refusal);
  const messageBox = await page.locator('#view .fence-message tspan').first().boundingBox();
  const picture = await page.locator('#view').boundingBox();
  check(message.startsWith('fences[2] (zone') && / at \d+\.\d+ s/.test(message) && messageBox &&
    messageBox.x <= crossed[2].area.left + 5 && messageBox.x + messageBox.width >= crossed[2].area.left &&
    Math.abs(messageBox.y - crossed[2].area.top) < 60 && messageBox.x >= picture.x && messageBox.x + messageBox.width <= picture.x + picture.width,
  'and its message stands beside it, inside the picture: ' + message);
  await shoot(page, 'desk-fence-crossed.png');
  await page.locator('#load').setInputFiles(path.join(sourceDir, 'examples', 'ptp2-fig4.yaml'));
  await page.waitForFunction(() => document.querySelectorAll('#view g.fence').length === 0);
  check(await page.locator('#view .fence-label, #view .fence-message').count() === 0, 'a program without fences draws none');

  // The refused connection the test provoked is logged by Chromium, once; nothing else may be.
  const refused = errors.filter((e) => e.includes('net::ERR_CONNECTION_REFUSED'));
  const others = errors.filter((e) => !refused.includes(e));
  check(others.length === 0 && refused.length <= 1, 'the page logged no error ' + errors.join(' | '));
  check(foreign.length === 0, 'the page asked nothing of any other host ' + foreign.join(' '));
} finally {
  await browser.close();
  server.kill();
}
finish();
