// PTP2's panel: nodal points stored from the fixture's present position (moved by the sliders,
// the keys or a gamepad), their interpolation and timing.
import type { Triple } from './api';
import { coordinateNames, coordinateUnit, element, jointMachine, round, state, TIMED_MODES } from './desk';
import { cylinderControls } from './machine';
import { field, nodeTable } from './page';
import { renderPanel } from './panels';
import { siValue } from './quantity';

export function ptp2Panel(): HTMLElement[] {
  const s = state.ptp2;
  const store = element('button', { type: 'button', id: 'store' }, ['Store pose (Enter)']);
  store.addEventListener('click', storePose);
  const interpolation = element('select', { 'data-key': 'interpolation' },
    state.schema!.interpolations.map((name) => element('option', { value: name }, [name])));
  interpolation.value = s.interpolation;
  interpolation.addEventListener('change', () => { s.interpolation = interpolation.value; });
  const mode = element('select', { 'data-key': 'timing.mode' },
    state.schema!.timing_modes.map((name) => element('option', { value: name }, [name])));
  mode.value = s.mode;
  mode.addEventListener('change', () => { s.mode = mode.value; renderPanel(); });
  const coordinate = jointMachine() ? 'angle' : 'length';
  const rows = s.points.map((point, k) => [0, 1, 2].map((c) =>
    field(`points[${k}][${c}]`, point[c], (v) => { point[c] = siValue(v, coordinate); }, undefined, coordinate)));
  const parts: HTMLElement[] = [
    element('p', { class: 'hint' }, ['Move the fixture with the sliders or hold the keys, then store the pose as a nodal point ' +
      '(the paper\'s "tracing the fixture\'s current position").']),
    cylinderControls(), store,
    element('label', {}, ['Interpolation ', interpolation]),
    element('label', {}, ['Timing ', mode]),
  ];
  if (TIMED_MODES.includes(s.mode)) {
    parts.push(field('timing.total_time', s.total_time, (v) => { s.total_time = v; }, 'Total time [s]', 'time'));
  }
  const unit = coordinateUnit();
  // On a machine imported from URDF, the poses are the URDF's joint positions q, by joint name.
  parts.push(nodeTable(coordinateNames().map((name) => `${name} [${unit}]`), rows, (k) => s.points.splice(k, 1)));
  return parts;
}

/** The fixture's present position as the next nodal point (the Store button, Enter). */
export function storePose(): void {
  if (state.method !== 'ptp2' || !state.drive) return;
  state.ptp2.points.push(state.drive.position.map((v) => round(v, 6)) as Triple);
  renderPanel();
}
