// Editing the nodal points on the picture (PTP1's and CPC's): the mouse places, drags and selects
// them; with the picture focused, the keys move, select and delete them.
import type { Point } from './api';
import { round, state } from './desk';
import { addCpcPoint } from './cpc';
import { nodePoints, panel, pointKey, redrawNodes, unreadable, view } from './page';
import { renderPanel } from './panels';
import { markStale } from './plan';
import { addPtp1Node } from './ptp1';
import type { NodeEvents } from './view';

export const nodeEvents: NodeEvents = {
  async add(point) {
    const p: Point = [round(point[0], 3), round(point[1], 3)];
    if (state.method === 'ptp1') {
      await addPtp1Node(p);
    } else if (state.method === 'cpc') {
      if (!addCpcPoint(p)) return;
    } else {
      return;
    }
    renderPanel();
  },
  move(index, point) {
    const p: Point = [round(point[0], 3), round(point[1], 3)];
    if (state.method === 'ptp1') {
      state.ptp1.points[index].x = p[0];
      state.ptp1.points[index].y = p[1];
    } else if (state.method === 'cpc') {
      state.cpc.points[index] = p;
    }
    const row = panel.querySelector(`[data-key="${pointKey(index)}"]`);
    row?.querySelectorAll<HTMLInputElement>('input').forEach((input, column) => {
      if (column >= 2) return;
      // The point dragged replaces what was typed there, readable or not.
      input.value = String(p[column]);
      unreadable.delete(input.dataset.key!);
      input.classList.remove('unreadable');
      input.removeAttribute('aria-invalid');
      input.title = '';
    });
    markStale();
    redrawNodes();
  },
  select(index) {
    state.selected = index;
    for (const row of panel.querySelectorAll('tr.selected')) row.classList.remove('selected');
    panel.querySelector(`[data-key="${pointKey(index)}"]`)?.classList.add('selected');
  },
};

/** On the picture (focused), the arrow keys move the selected nodal point by 1 cm (10 cm with
 * Shift), Delete removes it, and Tab-free keys [ and ] select the previous or next one. */
export function nodeKey(event: KeyboardEvent): boolean {
  if (state.method !== 'ptp1' && state.method !== 'cpc') return false;
  const count = nodePoints().length;
  const k = state.selected;
  const step = event.shiftKey ? 0.1 : 0.01;
  const moves: Record<string, Point> = { ArrowLeft: [-step, 0], ArrowRight: [step, 0], ArrowUp: [0, step], ArrowDown: [0, -step] };
  if (event.key in moves && k !== null && k < count) {
    const [x, y] = nodePoints()[k];
    view.events!.move(k, [x + moves[event.key][0], y + moves[event.key][1]]);
    return true;
  }
  if ((event.key === 'Delete' || event.key === 'Backspace') && k !== null && k < count) {
    if (state.method === 'ptp1') state.ptp1.points.splice(k, 1); else state.cpc.points.splice(k, 1);
    state.selected = null;
    renderPanel();
    return true;
  }
  if ((event.key === '[' || event.key === ']') && count > 0) {
    state.selected = k === null ? 0 : (k + (event.key === ']' ? 1 : count - 1)) % count;
    view.events!.select(state.selected);
    redrawNodes();
    return true;
  }
  return false;
}
