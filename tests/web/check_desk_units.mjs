// Browser test of the desk's fields with units: every table and panel takes what the files take
// ("2700 mm", "-1157 mm", "30 deg", "0.15 m/s"), read by the library's own unit table; a value
// that cannot be read is marked and keeps its text, and nothing is planned or downloaded until it
// is corrected, so that no NaN ever reaches a program.
//
//   node tests/web/check_desk_units.mjs --exmo build/exmo --out build/web-units-test [--chromium /usr/bin/chromium]
import { mkdirSync, readFileSync, rmSync } from 'node:fs';
import path from 'node:path';
import { check, deskActions, finish, openDesk, options, serve } from './harness.mjs';

const args = options(process.argv);
rmSync(args.out, { recursive: true, force: true });
mkdirSync(args.out, { recursive: true });
const { server, url } = await serve(args.exmo);
const { browser, page, errors } = await openDesk(args, url);
try {
  const { clickAt, plan, fieldErrors } = deskActions(page);
  const edit = async (key, text) => {
    await page.fill(`[data-key="${key}"]`, text);
    await page.press(`[data-key="${key}"]`, 'Tab');
  };
  const unreadable = (key) => page.locator(`[data-key="${key}"]`).evaluate((input) => input.classList.contains('unreadable'));
  const downloadedProgram = async (name) => {
    const [file] = await Promise.all([page.waitForEvent('download'), page.click('#download-yaml')]);
    const saved = path.join(args.out, name);
    await file.saveAs(saved);
    return readFileSync(saved, 'utf8');
  };
  const charts = () => page.locator('figure.chart').count();

  // ---- CPC: the path's points typed with units ----
  await page.selectOption('#method', 'cpc');
  await clickAt(2.7, -1.157);
  await page.waitForFunction(() => document.querySelectorAll('table.nodes tbody tr[data-key]').length === 1);
  await clickAt(1.5, -1.157);
  await page.waitForFunction(() => document.querySelectorAll('table.nodes tbody tr[data-key]').length === 2);
  await edit('path.points[0][0]', '2650 mm');
  await edit('path.points[0][1]', '-115.7 cm');
  await edit('speed', '150 mm/s');
  await edit('cutting_angle', '20 degrees');
  check(await page.locator('[data-key="path.points[0][0]"]').inputValue() === '2650 mm' &&
    !(await unreadable('path.points[0][0]')) && !(await unreadable('path.points[0][1]')),
    'the CPC table keeps "2650 mm" and "-115.7 cm" as typed, unmarked');
  const cpcYaml = await downloadedProgram('cpc.yaml');
  check(!cpcYaml.includes('nan') && /from:\s*\n?\s*-\s*2\.65\b|from: \[\s*2\.65/.test(cpcYaml),
    'the CPC program downloads with the point in m, no NaN:\n' + cpcYaml);
  await plan();
  let shown = await fieldErrors();
  check(shown.length === 0 && await charts() === 4, 'the CPC path typed in mm and cm plans ' + shown.join(' | '));

  // A value that cannot be read: marked, kept, and the plan and the download wait for it.
  await edit('path.points[1][0]', '15OO mm');
  check(await unreadable('path.points[1][0]') &&
    await page.locator('[data-key="path.points[1][0]"]').inputValue() === '15OO mm',
    'an unreadable x is marked and keeps its text');
  await page.click('#plan');
  shown = await fieldErrors();
  check(shown.length === 1 && shown[0].includes("unknown unit 'OO mm' in '15OO mm': expected a length"),
    'planning names the unreadable field beside it, with the units a length takes: ' + shown.join(' | '));
  const downloads = [];
  page.on('download', (download) => downloads.push(download));
  await page.click('#download-yaml');
  await page.waitForTimeout(500);
  check(downloads.length === 0, 'no program is downloaded while a field cannot be read');
  // Kept across a redraw of the panel (a method switch and back clears it; a redraw does not).
  await edit('speed', '0.15 m/s');
  check(await unreadable('path.points[1][0]'), 'the unreadable text stays marked after another edit');
  await edit('path.points[1][0]', '1.5 m');
  check(!(await unreadable('path.points[1][0]')), 'corrected, the field is no longer marked');
  await plan();
  shown = await fieldErrors();
  check(shown.length === 0 && await charts() === 4, 'corrected, CPC plans ' + shown.join(' | '));

  // ---- PTP1: a node typed in mm stays on the picture ----
  await page.selectOption('#method', 'ptp1');
  for (const [k, [x, y]] of [[2.6, -0.3], [2.3, -0.9], [2.0, -1.0]].entries()) {
    await clickAt(x, y);
    await page.waitForFunction((n) => document.querySelectorAll('table.nodes tbody tr[data-key]').length === n, k + 1);
  }
  await edit('points[1].x', '2300 mm');
  await edit('points[1].heading', '-150 deg');
  await edit('points[2].speed', '200 mm/s');
  check(await page.locator('#view circle.node').count() === 3, 'the node typed as "2300 mm" is still drawn');
  await edit('points[2].y', '-1 furlong');
  check(await unreadable('points[2].y'), 'a unit no length has is marked');
  await page.click('#plan');
  shown = await fieldErrors();
  check(shown.length === 1 && shown[0].includes("unknown unit 'furlong'"), 'PTP1 waits for it: ' + shown.join(' | '));
  await edit('points[2].y', '-1000 mm');
  const ptp1Yaml = await downloadedProgram('ptp1.yaml');
  check(ptp1Yaml.includes('x: 2300 mm') && ptp1Yaml.includes('y: -1000 mm') && !ptp1Yaml.includes('nan'),
    'the PTP1 program keeps the values as typed, which the files take:\n' + ptp1Yaml);
  await plan();
  shown = await fieldErrors();
  check(shown.length === 0 && await charts() === 4, 'PTP1 with nodes in mm and deg plans ' + shown.join(' | '));

  // ---- Cycle: lengths and speeds with units ----
  await page.selectOption('#method', 'cycle');
  await edit('depth', '300 mm');
  await edit('from_x', '2500 mm');
  await edit('stations', 'two');
  check(await unreadable('stations'), 'a count that is not a number is marked');
  await edit('stations', '1');
  await plan();
  shown = await fieldErrors();
  check(shown.length === 0 && await charts() === 4, 'the cycle with its depth in mm plans ' + shown.join(' | '));

  check(errors.length === 0, 'no console errors: ' + errors.join(' | '));
} finally {
  await browser.close();
  server.kill();
}
finish();
