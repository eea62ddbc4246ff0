// Quantities as the files take them: a bare number in SI, or a number and a unit ("2700 mm",
// "30°"), read by the library's own table of units (GET /api/schema's `units`), so that a field
// takes exactly what a program file takes.
import { state } from './desk';

/** A program schema's kind of quantity ($defs), or a plain number. */
export type Quantity = 'length' | 'angle' | 'time' | 'flow' | 'pressure' | 'speed' | 'acceleration' |
  'angular_speed' | 'angular_acceleration' | 'mass' | 'force_per_length' | 'number';

/** The library's units: per quantity its description and each symbol's factor to SI, and the
 * spellings folded onto the symbols before they are looked up ("°" → "deg"). */
export interface Units {
  quantities: Record<string, { description: string; units: Record<string, number> }>;
  spellings: [string, string][];
}

const NUMBER = /^[ \t]*(-?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?)[ \t]*(.*?)[ \t]*$/;

function describe(quantity: Quantity): string {
  return quantity === 'number' ? 'a number' : state.schema!.units.quantities[quantity].description;
}

function canonical(symbol: string): string {
  let folded = '';
  for (let k = 0; k < symbol.length;) {
    const spelling = state.schema!.units.spellings.find(([written]) => symbol.startsWith(written, k));
    if (spelling) {
      folded += spelling[1];
      k += spelling[0].length;
    } else {
      folded += symbol[k++];
    }
  }
  return folded;
}

/** The text's value in SI; throws an Error that quotes the text and names what was expected. */
export function readQuantity(text: string, quantity: Quantity): number {
  const match = NUMBER.exec(text);
  if (!match) throw new Error(`'${text}' is not ${describe(quantity)}`);
  const value = Number(match[1]);
  const symbol = match[4];
  if (symbol === '') return value;
  const factor = quantity === 'number' ? undefined : state.schema!.units.quantities[quantity].units[canonical(symbol)];
  if (factor === undefined) throw new Error(`unknown unit '${symbol}' in '${text}': expected ${describe(quantity)}`);
  // To 15 digits, so that "2750 mm" is 2.75 and not 2.7500000000000004 (1e-3 is not exact).
  return Number((value * factor).toPrecision(15));
}

/** The value in SI, or NaN where it cannot be read (which is then drawn nowhere). */
export function siValue(value: number | string, quantity: Quantity): number {
  if (typeof value === 'number') return value;
  try {
    return readQuantity(value, quantity);
  } catch {
    return Number.NaN;
  }
}
