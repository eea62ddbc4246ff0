// The program's work-space fences (docs/fences.md) as the picture draws them, and the fences that
// a refused plan's message names.
import type { Point } from './api';
import { state } from './desk';
import { siValue } from './quantity';

export type FenceType = 'ceiling' | 'floor' | 'front_wall' | 'cab_wall' | 'zone';

/** A fence in metres: a ceiling's or floor's y or a wall's x (`level`), or a zone's polygon. */
export interface Fence { type: FenceType; level: number; polygon: Point[] }

/** What a refused plan said of the fences: the ones it crossed, the deepest first, and why. */
export interface FenceBreak { crossed: number[]; message: string }

/** The loaded program's fences by their index, null where one cannot be read (it is then drawn
 * nowhere, and the server says why); none when `fences` names a file, which only the server reads. */
export function programFences(): (Fence | null)[] {
  const list = state.extra.fences;
  if (!Array.isArray(list)) return [];
  return list.map((item: Record<string, unknown>) => {
    const type = item?.type as FenceType;
    const value = type === 'ceiling' || type === 'floor' ? item.y : item.x;
    const polygon = type === 'zone' && Array.isArray(item.polygon)
      ? (item.polygon as [number | string, number | string][]).map(([x, y]) => [siValue(x, 'length'), siValue(y, 'length')] as Point)
      : [];
    const level = type === 'zone' ? 0 : siValue(value as number | string, 'length');
    const readable = type === 'zone' ? polygon.length >= 3 && polygon.flat().every(Number.isFinite)
      : ['ceiling', 'floor', 'front_wall', 'cab_wall'].includes(type) && Number.isFinite(level);
    return readable ? { type, level, polygon } : null;
  });
}

/** The fences a plan's error crosses, from its message ("ptp2: fences[0] (…): …; it also crosses
 * fences[2] (…) …"); null for any other error. */
export function fenceBreak(message: string): FenceBreak | null {
  const text = message.replace(/^program:\d+: /, '');
  if (!/^\w+: fences\[\d+\] \(/.test(text)) return null;
  const crossed = [...text.matchAll(/fences\[(\d+)\] \(/g)].map((match) => Number(match[1]));
  return { crossed, message: text.slice(text.indexOf('fences[')) };
}
