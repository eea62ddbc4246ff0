// The program file's JSON Schema (schema/program.schema.json, GET /api/schema/program): a program
// loaded from a file, and each program the desk sends, is checked against it first, and its first
// fault is reported by its key path (`points[1].x`) so that it stands beside its input.
import Ajv2020, { type ErrorObject, type ValidateFunction } from 'ajv/dist/2020';
import { ApiError } from './api';

let validate: ValidateFunction | null = null;

/** Fetches and compiles the schema; called once when the desk starts. */
export async function loadProgramSchema(): Promise<void> {
  const response = await fetch('/api/schema/program');
  if (!response.ok) throw new Error(`GET /api/schema/program answered ${response.status}`);
  // The schema puts bounds beside quantities that may also be strings with units ("10 ms"): the
  // bounds apply to bare numbers, which strictTypes would refuse to compile.
  validate = new Ajv2020({ allErrors: true, verbose: true, strictTypes: false }).compile(await response.json());
}

/** `/points/1/x` as the library writes a key: `points[1].x`. */
function keyOf(pointer: string, child?: string): string {
  const parts = pointer.split('/').slice(1).map((part) => part.replace(/~1/g, '/').replace(/~0/g, '~'));
  if (child !== undefined) parts.push(child);
  return parts.reduce((key, part) => /^\d+$/.test(part) ? `${key}[${part}]` : key === '' ? part : `${key}.${part}`, '');
}

/** The fault to report: the one the reader would report first, reading from the root down (the
 * shallowest, an unknown key before a missing one before a wrong value), an anyOf standing for
 * the alternatives under it; the `if` of a method's or a kind's branch is not a fault of its own. */
function chosen(errors: ErrorObject[]): ErrorObject {
  const alternatives = errors.filter((e) => e.keyword === 'anyOf');
  const kept = errors.filter((e) => e.keyword !== 'if' && !alternatives.some((a) =>
    a !== e && e.instancePath === a.instancePath && e.schemaPath.startsWith(a.schemaPath.replace(/anyOf$/, ''))));
  const order = ['additionalProperties', 'required'];
  const rank = (e: ErrorObject) => e.instancePath.split('/').length * 3 +
    (order.includes(e.keyword) ? order.indexOf(e.keyword) : order.length);
  return kept.reduce((best, e) => rank(e) < rank(best) ? e : best, kept[0] ?? errors[0]);
}

function described(error: ErrorObject): { key: string; message: string; kind: string } {
  const params = error.params as Record<string, unknown>;
  const at = keyOf(error.instancePath);
  switch (error.keyword) {
    case 'additionalProperties': {
      const known = Object.keys((error.parentSchema as { properties?: object })?.properties ?? {});
      return { key: keyOf(error.instancePath, String(params.additionalProperty)), kind: 'key',
        message: `unknown key (expected one of: ${known.join(', ')})` };
    }
    case 'required':
      return { key: keyOf(error.instancePath, String(params.missingProperty)), kind: 'key', message: 'missing required key' };
    case 'enum':
      return { key: at, kind: 'value', message: `expected one of: ${(params.allowedValues as unknown[]).join(', ')}` };
    case 'anyOf': {
      const description = (error.parentSchema as { description?: string })?.description;
      return { key: at, kind: 'value', message: description ? `expected ${description}` : error.message ?? 'not valid' };
    }
    default:
      return { key: at, kind: 'value', message: error.message ?? 'not valid' };
  }
}

/** The program, if the schema takes it (or is not loaded); otherwise throws its first fault as
 * an ApiError keyed as the server keys a program's inputs (`program.points[1].x`). */
export function checkProgram<T>(program: T): T {
  if (validate === null || validate(program)) return program;
  const { key, message, kind } = described(chosen(validate.errors ?? []));
  throw new ApiError(0, { message: key ? `${key}: ${message}` : message, kind, key: key ? `program.${key}` : 'program', line: null });
}
