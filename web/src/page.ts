// The parts of the page every module draws into (the picture, the charts, the method panel), the
// fields and node tables the panels are made of, and the nodal points drawn on the picture.
import type { Point } from './api';
import { $, element, numeric, state, valueOf, type Value } from './desk';
import { renderPanel } from './panels';
import { Charts } from './plots';
import { FixtureView } from './view';

export const view = new FixtureView($<HTMLElement>('view') as unknown as SVGSVGElement);
export const charts = new Charts($('charts'));
export const panel = $<HTMLDivElement>('method-panel');

/** A text field bound to a value; `key` is the program key the server names in its errors. */
export function field(key: string, value: Value, set: (value: Value) => void, label?: string): HTMLElement {
  const input = element('input', { type: 'text', inputmode: 'decimal', 'data-key': key, value: String(value), size: '7' });
  input.addEventListener('change', () => { set(valueOf(input.value)); redrawNodes(); });
  return label ? element('label', {}, [label + ' ', input]) : input;
}

// ---- The nodal points on the picture ----

export function nodePoints(): Point[] {
  if (state.method === 'ptp1') return state.ptp1.points.map((p) => [numeric(p.x), numeric(p.y)] as Point);
  if (state.method === 'cpc') return state.cpc.points;
  return [];
}

export function redrawNodes(faulty: Set<number> = new Set()): void {
  view.setNodes(nodePoints().filter((p) => p.every(Number.isFinite)), state.selected, faulty);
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
    button.addEventListener('click', () => { remove(index); state.selected = null; renderPanel(); });
    const row = element('tr', { 'data-key': pointKey(index), 'data-node': String(index) },
      [element('td', {}, [String(index)]), ...cells.map((cell) => element('td', {}, [cell])), element('td', {}, [button])]);
    if (index === state.selected) row.classList.add('selected');
    body.append(row);
  });
  table.append(body);
  return table;
}
