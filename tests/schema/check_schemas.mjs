// Validates every example program and machine file against the JSON Schemas in schema/, and
// checks that broken files are refused at the key that breaks them (so the desk can place the
// error there). Run by ctest as Schema.ValidatesTheExamples (cmake/schema.cmake):
//
//   node tests/schema/check_schemas.mjs
import { readFileSync, readdirSync } from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { check, finish } from '../web/harness.mjs';

const root = path.join(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
const require = createRequire(path.join(root, 'web', 'package.json'));
const Ajv2020 = require('ajv/dist/2020').default;
const YAML = require('yaml');

// Bounds sit beside quantities that may also be strings with units ("10 ms"); they apply to bare
// numbers, which strictTypes would refuse to compile.
const ajv = new Ajv2020({ allErrors: true, strictTypes: false });
const schemaOf = (name) => JSON.parse(readFileSync(path.join(root, 'schema', name + '.schema.json'), 'utf8'));
const validate = { program: ajv.compile(schemaOf('program')), machine: ajv.compile(schemaOf('machine')) };

const describe = (errors) => (errors ?? []).map((e) => `${e.instancePath || '/'} ${e.message}`).join('; ');

// Every YAML file under examples/ and machines/: a program has a `method`, a machine has none.
const files = [];
for (const folder of ['examples', 'examples/urdf', 'machines']) {
  for (const name of readdirSync(path.join(root, folder))) {
    if (name.endsWith('.yaml')) files.push(path.join(folder, name));
  }
}
const read = (file) => YAML.parse(readFileSync(path.join(root, file), 'utf8'));
check(files.length >= 11, `found ${files.length} example files`);
for (const file of files) {
  const document = read(file);
  const kind = 'method' in document ? 'program' : 'machine';
  const valid = validate[kind](document);
  check(valid, `${file} is a valid ${kind}${valid ? '' : ': ' + describe(validate[kind].errors)}`);
}

// Broken files: each must be refused, with an error at the key named.
const broken = [
  ['program', 'examples/ptp2-fig3.yaml', (p) => { p.speeed = 1; }, '', 'an unknown key'],
  ['program', 'examples/ptp2-fig3.yaml', (p) => { p.timing.mode = 'fastest'; }, '/timing/mode', 'an unknown timing mode'],
  ['program', 'examples/ptp2-fig3.yaml', (p) => { delete p.timing; }, '', 'PTP2 without timing'],
  ['program', 'examples/ptp2-fig3.yaml', (p) => { p.points[1] = [1.0, 1.3]; }, '/points/1', 'a node of two values'],
  ['program', 'examples/ptp2-fig3.yaml', (p) => { p.timing = { mode: 'proportional' }; }, '/timing', 'proportional without total_time'],
  ['program', 'examples/ptp2-fig4.yaml', (p) => { p.limits.pump_flow = '30 gallons'; }, '/limits/pump_flow', 'a flow in an unknown unit'],
  ['program', 'examples/ptp2-fig4.yaml', (p) => { p.limits.pump_flow = -1; }, '/limits/pump_flow', 'a negative pump flow'],
  ['program', 'examples/ptp1-fig1.yaml', (p) => { delete p.points[2].heading; }, '/points/2', 'a PTP1 node without heading'],
  ['program', 'examples/ptp1-fig1.yaml', (p) => { p.points[0].x = '2.6 deg'; }, '/points/0/x', 'a length in degrees'],
  ['program', 'examples/cpc-fig7.yaml', (p) => { p.path.radius = 1; }, '/path', 'a line with a radius'],
  ['program', 'examples/cycle-trench.yaml', (p) => { p.grade = '1:2'; }, '', 'a trench with a grade'],
  ['program', 'examples/cycle-trench.yaml', (p) => { p.utilization = { pump: 1.5 }; }, '/utilization/pump', 'a share above 1'],
  ['program', 'examples/teach-in-cycle.yaml', (p) => { p.faults = [{ kind: 'pump_drop', at: 1 }]; }, '/faults/0', 'a pump drop without fraction'],
  ['program', 'examples/teach-in-cycle.yaml', (p) => { p.simulation = { controller: 'pid' }; }, '/simulation/controller', 'an unknown controller'],
  ['machine', 'machines/exact.yaml', (m) => { m.boom.lenght = m.boom.length; delete m.boom.length; }, '/boom', 'a misspelt key'],
  ['machine', 'machines/exact.yaml', (m) => { m.cylinders.arm.min_length = '1046 furlongs'; }, '/cylinders/arm/min_length', 'a length in an unknown unit'],
  ['machine', 'machines/exact.yaml', (m) => { m.assembly.link = 'up'; }, '/assembly/link', 'an unknown assembly'],
  ['machine', 'examples/urdf/excavator.yaml', (m) => { delete m.joints.arm.urdf_sign; }, '/joints/arm', 'a URDF mapping without its sign'],
  ['machine', 'examples/urdf/excavator.yaml', (m) => { m.hydraulics = {}; }, '', 'a joint machine with hydraulics'],
];
for (const [kind, file, breakIt, at, what] of broken) {
  const document = read(file);
  breakIt(document);
  const valid = validate[kind](document);
  const places = (validate[kind].errors ?? []).map((e) => e.instancePath);
  check(!valid && places.includes(at),
        `${file} with ${what} is refused at '${at}' (errors: ${valid ? 'none' : describe(validate[kind].errors)})`);
}

finish();
