// The work cycle's panel (the paper's section 2, `method: cycle`): a trench's level passes or a
// slope's passes parallel to its face, deeper each time, cut as CPC passes at one or more
// stations with the machine travelling between them. Every key of the program is a field.
import { cutFields } from './cpc';
import { element, state } from './desk';
import { field } from './page';
import { renderPanel } from './panels';
import { siValue } from './quantity';

export function cyclePanel(): HTMLElement[] {
  const s = state.cycle;
  const kind = element('select', { 'data-key': 'kind' }, [
    element('option', { value: 'trench' }, ['trench (level passes below the ground)']),
    element('option', { value: 'slope' }, ['slope (passes parallel to a face)'])]);
  kind.value = s.kind;
  kind.addEventListener('change', () => { s.kind = kind.value as 'trench' | 'slope'; renderPanel(); });
  const parts: HTMLElement[] = [
    element('p', { class: 'hint' }, ['Each pass is dragged towards the machine from x = from_x to to_x, ' +
      'depth_per_pass deeper than the last until depth, the bucket lifted clearance over the surface between passes; ' +
      'then the machine travels to the next station. Lengths in m, angles in rad (units such as "30 deg" work too).']),
    element('label', {}, ['Kind ', kind]),
  ];
  // A slope's face: an angle, or a ratio "rise:run"; a trench's passes are level and take none.
  if (s.kind === 'slope') parts.push(field('grade', s.grade, (v) => { s.grade = v; }, 'Grade (angle or "rise:run")'));
  parts.push(
    field('depth', s.depth, (v) => { s.depth = v; }, 'Depth [m]', 'length'),
    field('depth_per_pass', s.depth_per_pass, (v) => { s.depth_per_pass = v; }, 'Depth per pass [m]', 'length'),
    field('from_x', s.from_x, (v) => { s.from_x = v; }, 'From x [m]', 'length'),
    field('to_x', s.to_x, (v) => { s.to_x = v; }, 'To x [m]', 'length'),
    field('clearance', s.clearance, (v) => { s.clearance = v; }, 'Clearance [m]', 'length'),
    ...cutFields(s),
    // The travel fields appear with a second station: one station never travels.
    field('stations', s.stations, (v) => { s.stations = v; renderPanel(); }, 'Stations', 'number'),
  );
  if (travels()) {
    parts.push(element('span', { 'data-key': 'travel' }, [
      field('travel.distance', s.travel.distance, (v) => { s.travel.distance = v; }, 'Travel [m]', 'length'),
      field('travel.speed', s.travel.speed, (v) => { s.travel.speed = v; }, 'at [m/s]', 'speed')]));
  }
  return parts;
}

/** Whether the machine travels between stations: unless there is one (text that is no number
 * is sent with the travel too, for the server to name what is wrong). */
export function travels(): boolean {
  return siValue(state.cycle.stations, 'number') !== 1;
}
