// The parts of the page every module draws into (the picture, the charts, the method panel), the
// fields and node tables the panels are made of, and the nodal points drawn on the picture.
import type { Point } from './api';
import { $, element, state, valueOf, type Value } from './desk';
import { programFences } from './fences';
import { renderPanel } from './panels';
import { readQuantity, siValue, type Quantity } from './quantity';
import { Charts } from './plots';
import { FixtureView } from './view';

export const view = new FixtureView($<HTMLElement>('view') as unknown as SVGSVGElement);
export const charts = new Charts($('charts'));
export const panel = $<HTMLDivElement>('method-panel');

/** The text of each field that cannot be read, by its program key, with why: kept, and shown
 * marked, until it is corrected or the panel's points change; the plan waits for it. */
export const unreadable = new Map<string, { text: string; why: string }>();

/** A text field bound to a value; `key` is the program key the server names in its errors.
 * Given a quantity, the text is read as the files read it ("2700 mm"): a value that can be read is
 * set as typed, and one that cannot is marked and keeps its text, the value left as it was. */
export function field(key: string, value: Value, set: (value: Value) => void, label?: string,
  quantity?: Quantity): HTMLElement {
  const kept = unreadable.get(key);
  const input = element('input', { type: 'text', inputmode: 'decimal', 'data-key': key, value: kept?.text ?? String(value), size: '7' });
  const mark = (why: string | null) => {
    input.classList.toggle('unreadable', why !== null);
    if (why === null) input.removeAttribute('aria-invalid'); else input.setAttribute('aria-invalid', 'true');
    input.title = why ?? '';
  };
  mark(kept?.why ?? null);
  input.addEventListener('change', () => {
    const text = input.value;
    try {
      if (quantity) readQuantity(text, quantity);
    } catch (error) {
      const why = (error as Error).message;
      unreadable.set(key, { text, why });
      mark(why);
      return;
    }
    unreadable.delete(key);
    mark(null);
    set(valueOf(text));
    redrawNodes();
  });
  return label ? element('label', {}, [label + ' ', input]) : input;
}

/** The first field that cannot be read, as an error to show beside it before anything is sent. */
export function firstUnreadable(): { key: string; message: string } | null {
  for (const [key, { why }] of unreadable) return { key, message: why };
  return null;
}

// ---- The nodal points on the picture ----

export function nodePoints(): Point[] {
  if (state.method === 'ptp1') return state.ptp1.points.map((p) => [siValue(p.x, 'length'), siValue(p.y, 'length')] as Point);
  if (state.method === 'cpc') return state.cpc.points;
  return [];
}

export function redrawNodes(faulty: Set<number> = new Set()): void {
  view.setNodes(nodePoints().filter((p) => p.every(Number.isFinite)), state.selected, faulty);
  view.setFences(programFences(), state.fenceBreak);
}

/** The program key of nodal point `index`, as the server names it in its errors. */
export function pointKey(index: number): string {
  return (state.method === 'cpc' ? 'path.points' : 'points') + `[${index}]`;
}

export function nodeTable(headers: string[], rows: HTMLElement[][], remove: (index: number) => void): HTMLTableElement {
  const table = element('table', { class: 'nodes', 'data-key': state.method === 'cpc' ? 'path' : 'points' });
  table.append(element('thead', {}, [element('tr', {}, ['#', ...headers, ''].map((h) => element('th', {}, [h])))]));
  const body = element('tbody');
  rows.forEach((cells, index) => {
    const button = element('button', { type: 'button', title: 'delete nodal point ' + index }, ['✕']);
    // The rows after it are renumbered, so texts kept by key would land on other points.
    button.addEventListener('click', () => { remove(index); unreadable.clear(); state.selected = null; renderPanel(); });
    const row = element('tr', { 'data-key': pointKey(index), 'data-node': String(index) },
      [element('td', {}, [String(index)]), ...cells.map((cell) => element('td', {}, [cell])), element('td', {}, [button])]);
    if (index === state.selected) row.classList.add('selected');
    body.append(row);
  });
  table.append(body);
  return table;
}
