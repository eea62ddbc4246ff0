// PTP1's panel: nodal points in the work space, placed by clicking the picture (each gets the
// heading that reaches it and a cutting angle the bucket can take there) and edited in a table.
import { api, type Point } from './api';
import { element, round, state, wrapAngle } from './desk';
import { field, nodeTable } from './page';
import { siValue, type Quantity } from './quantity';

export function ptp1Panel(): HTMLElement[] {
  const s = state.ptp1;
  const quantities: Record<keyof typeof s.points[number], Quantity> =
    { x: 'length', y: 'length', speed: 'speed', heading: 'angle', cutting_angle: 'angle' };
  const rows = s.points.map((node, k) => (['x', 'y', 'speed', 'heading', 'cutting_angle'] as const)
    .map((name) => field(`points[${k}].${name}`, node[name], (v) => { node[name] = v; }, undefined, quantities[name])));
  return [
    element('p', { class: 'hint' }, ['Click the picture to place a nodal point, drag one to move it; edit them below. ' +
      'Heading g and cutting angle f in rad, speed r in m/s (units such as "30 deg" work too). ' +
      'On the picture, the arrow keys move the selected point (Shift: 10 cm), [ and ] select, Delete removes.']),
    field('total_time', s.total_time, (v) => { s.total_time = v; }, 'Total time [s, or min]'),
    nodeTable(['x [m]', 'y [m]', 'speed [m/s]', 'heading [rad]', 'cutting angle [rad]'], rows,
      (k) => s.points.splice(k, 1)),
  ];
}

/** The cutting angle nearest `wanted` that the bucket can take at `point` moving along `heading`,
 * from the bucket angles the server finds feasible there; `wanted` when it cannot tell. */
async function feasibleCuttingAngle(point: Point, heading: number, wanted: number): Promise<number> {
  const machine = state.machine!;
  try {
    const reach = await api.reach(state.machineName, point);
    const teeth = machine.teeth_angle;
    // cutting angle f = teeth direction − heading, and the teeth direction is φ + teeth_angle.
    let best = wanted, distance = Infinity;
    for (const [low, high] of reach.bucket_angles) {
      for (const turn of [-2 * Math.PI, 0, 2 * Math.PI]) {
        const lowF = low + teeth - heading + turn, highF = high + teeth - heading + turn;
        const f = Math.min(highF, Math.max(lowF, wanted));
        if (Math.abs(f - wanted) < distance) { distance = Math.abs(f - wanted); best = f; }
      }
    }
    // A little inside the range, so that the node is not on its edge.
    return round(wrapAngle(best === wanted ? wanted : best + Math.sign(wanted - best) * -0.02), 3);
  } catch {
    return wanted;
  }
}

/** A click on the picture at `p`: the next nodal point, selected. */
export async function addPtp1Node(p: Point): Promise<void> {
  const nodes = state.ptp1.points;
  const previous = nodes[nodes.length - 1];
  let heading = -Math.PI / 2, wanted = 0.4;
  if (previous) {
    heading = round(Math.atan2(p[1] - siValue(previous.y, 'length'), p[0] - siValue(previous.x, 'length')), 3);
    // The cutting angle is referred to the direction of motion: at the previous node, now
    // passed on the way here, halfway round its turn from the segment before. Its cutting angle
    // is kept where the bucket can take it there; its speed stays (the planner slows the
    // stretch around the corner where the limits need it, naming the node).
    const before = nodes.length >= 2
      ? Math.atan2(siValue(previous.y, 'length') - siValue(nodes[nodes.length - 2].y, 'length'),
        siValue(previous.x, 'length') - siValue(nodes[nodes.length - 2].x, 'length'))
      : heading;
    const direction = round(before + 0.5 * wrapAngle(heading - before), 3);
    const f = siValue(previous.cutting_angle, 'angle');
    if (Number.isFinite(f)) {
      previous.cutting_angle = round(await feasibleCuttingAngle(
        [siValue(previous.x, 'length'), siValue(previous.y, 'length')], direction, f), 3);
      previous.heading = direction;
      wanted = siValue(previous.cutting_angle, 'angle');
    }
  }
  const cutting = await feasibleCuttingAngle(p, heading, Number.isFinite(wanted) ? wanted : 0.4);
  nodes.push({ x: p[0], y: p[1], speed: 0.2, heading, cutting_angle: cutting });
  state.selected = nodes.length - 1;
}
