// CPC's panel: a line through two clicked points or an arc through three (start, on, end), its
// speed and cutting angle, Δδ of eq. (7) and its range.
import type { Point } from './api';
import { element, state, type Value } from './desk';
import { field, nodeTable } from './page';
import { siValue } from './quantity';
import { renderPanel } from './panels';

export function cpcPanel(): HTMLElement[] {
  const s = state.cpc;
  const type = element('select', { 'data-key': 'path.type' }, [
    element('option', { value: 'line' }, ['line (2 points)']), element('option', { value: 'arc' }, ['arc (start, on, end)'])]);
  type.value = s.type;
  type.addEventListener('change', () => { s.type = type.value as 'line' | 'arc'; s.points = s.points.slice(0, s.type === 'line' ? 2 : 3); renderPanel(); });
  const close = element('input', { type: 'checkbox', 'data-key': 'close_cycle' });
  close.checked = s.close_cycle;
  close.addEventListener('change', () => { s.close_cycle = close.checked; });
  const rows = s.points.map((point, k) => [0, 1].map((c) =>
    field(`path.points[${k}][${c}]`, point[c], (v) => { point[c] = siValue(v, 'length'); }, undefined, 'length')));
  return [
    element('p', { class: 'hint' }, ['Click the picture to place the path\'s points, drag them to move them.']),
    element('label', {}, ['Path ', type]),
    ...cutFields(s),
    element('label', {}, [close, ' close the cycle']),
    nodeTable(['x [m]', 'y [m]'], rows, (k) => s.points.splice(k, 1)),
  ];
}

/** How a CPC path is cut, and each pass of a cycle: the speed, the cutting angle δ₀, Δδ of eq. (7)
 * and its range. */
export function cutFields(cut: { speed: Value; cutting_angle: Value; cutting_angle_step: Value; range: [Value, Value] }): HTMLElement[] {
  return [
    field('speed', cut.speed, (v) => { cut.speed = v; }, 'Speed [m/s]', 'speed'),
    field('cutting_angle', cut.cutting_angle, (v) => { cut.cutting_angle = v; }, 'Cutting angle δ₀ [rad]', 'angle'),
    field('cutting_angle_step', cut.cutting_angle_step, (v) => { cut.cutting_angle_step = v; }, 'Step Δδ [rad]', 'angle'),
    element('span', { 'data-key': 'cutting_angle_range' }, [
      field('cutting_angle_range[0]', cut.range[0], (v) => { cut.range[0] = v; }, 'Range [rad]', 'angle'),
      field('cutting_angle_range[1]', cut.range[1], (v) => { cut.range[1] = v; }, '…', 'angle')]),
  ];
}

/** A click on the picture at `p`: the path's next point, while it has fewer than it needs.
 * Whether it was placed. */
export function addCpcPoint(p: Point): boolean {
  const needed = state.cpc.type === 'line' ? 2 : 3;
  if (state.cpc.points.length >= needed) return false;
  state.cpc.points.push(p);
  state.selected = state.cpc.points.length - 1;
  return true;
}
