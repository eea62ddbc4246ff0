// Browser test of the desk's schema check (web/src/schema.ts): a loaded program the program
// schema refuses is not taken, its fault named by its key; a program edited into one the schema
// refuses is not sent, and its fault stands under the field of its key. Registered by
// cmake/schema.cmake as WebBrowser.DeskChecksTheSchema:
//
//   node tests/schema/check_desk_schema.mjs --exmo build/exmo --out build/desk-schema-test
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { check, deskActions, finish, openDesk, options, serve, sourceDir } from '../web/harness.mjs';

const args = options(process.argv);
const { server, url } = await serve(args.exmo);
const { browser, page, errors } = await openDesk(args, url);
try {
  const { plan, fieldErrors } = deskActions(page);
  const planned = [];
  page.on('request', (request) => {
    if (request.url().endsWith('/api/plan')) planned.push(request.url());
  });
  const fig1 = readFileSync(path.join(sourceDir, 'examples', 'ptp1-fig1.yaml'), 'utf8');

  // A misspelt key: refused at load, by its key, and the file input forgets the file.
  await page.locator('#load').setInputFiles({ name: 'typo.yaml', mimeType: 'application/yaml',
    buffer: Buffer.from(fig1.replace('total_time:', 'totl_time:')) });
  await page.waitForSelector('label.file + p.field-error');
  const loadError = await page.locator('label.file + p.field-error').textContent();
  check(loadError.startsWith('typo.yaml: totl_time: unknown key (expected one of: ') && loadError.includes('total_time'),
    'a loaded program with a misspelt key is refused by its key: ' + loadError);
  check(await page.locator('#load').inputValue() === '', 'and the file input forgets it');

  // The program itself loads and plans.
  await page.locator('#load').setInputFiles({ name: 'fig1.yaml', mimeType: 'application/yaml', buffer: Buffer.from(fig1) });
  await page.waitForFunction(() => document.querySelector('#method').value === 'ptp1');
  await plan();
  check((await fieldErrors()).length === 0 && planned.length === 1, 'Fig. 1 loads and plans: ' + (await fieldErrors()).join(' | '));

  // A time in an unknown unit: not sent, and its fault under total_time's field.
  await page.fill('[data-key="total_time"]', '22 furlongs');
  await page.press('[data-key="total_time"]', 'Tab');
  await plan();
  const timeError = page.locator('label:has([data-key="total_time"]) + p.field-error');
  const timeText = (await timeError.count()) ? await timeError.textContent() : '';
  check(timeText.startsWith('expected a time: a bare number in s, or a string with a unit: ms, s'),
    'a time in furlongs is refused under its field: ' + timeText);
  check(planned.length === 1, 'and nothing was sent to /api/plan (' + planned.length + ' plans in all)');
  check(errors.length === 0, 'the page logged no error ' + errors.join(' | '));
} finally {
  await browser.close();
  server.kill();
}
finish();
