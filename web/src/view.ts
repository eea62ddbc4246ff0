// The fixture drawn to scale in the machine frame (x forward, y up, metres): the reachable
// workspace shaded, the ground and base, the bodies, the three cylinders and the bucket linkage,
// the planned tool path and the nodal points, which the mouse places and drags.
import type { Fixture, Machine, Point } from './api';

const SVG = 'http://www.w3.org/2000/svg';

function svg<K extends keyof SVGElementTagNameMap>(tag: K, attributes: Record<string, string | number> = {},
  parent?: Element): SVGElementTagNameMap[K] {
  const node = document.createElementNS(SVG, tag);
  for (const [key, value] of Object.entries(attributes)) node.setAttribute(key, String(value));
  parent?.append(node);
  return node;
}

function points(list: Point[]): string {
  return list.map(([x, y]) => x.toFixed(4) + ',' + y.toFixed(4)).join(' ');
}

export interface NodeEvents {
  /** A click on the picture away from any nodal point. */
  add(point: Point): void;
  /** A nodal point dragged to `point`. */
  move(index: number, point: Point): void;
  select(index: number): void;
}

export class FixtureView {
  private readonly world: SVGGElement;
  private readonly workspace: SVGPathElement;
  private readonly ground: SVGLineElement;
  private readonly base: SVGPolygonElement;
  private readonly toolPath: SVGPolylineElement;
  private readonly trail: SVGPolylineElement;
  private readonly actualPath: SVGPolylineElement;
  private readonly fixture: SVGGElement;
  private readonly nodes: SVGGElement;
  private nodeRadius = 0.05;
  private dragging: number | null = null;
  /** A press on a nodal point ends in a click on the picture, which must not add a point. */
  private pressedNode = false;
  events: NodeEvents | null = null;

  constructor(private readonly root: SVGSVGElement) {
    // y points up in the machine frame and down on the screen.
    this.world = svg('g', { transform: 'scale(1,-1)' }, root);
    this.workspace = svg('path', { class: 'workspace' }, this.world);
    this.ground = svg('line', { class: 'ground' }, this.world);
    this.base = svg('polygon', { class: 'base' }, this.world);
    this.toolPath = svg('polyline', { class: 'tool-path' }, this.world);
    this.trail = svg('polyline', { class: 'trail' }, this.world);
    this.actualPath = svg('polyline', { class: 'actual-path' }, this.world);
    this.fixture = svg('g', { class: 'fixture' }, this.world);
    this.nodes = svg('g', { class: 'nodes' }, this.world);
    root.addEventListener('click', (event) => {
      if (this.pressedNode) {
        this.pressedNode = false;
        return;
      }
      if (this.events && !(event.target as Element).closest('.node')) this.events.add(this.toMachine(event));
    });
    root.addEventListener('pointermove', (event) => {
      if (this.dragging !== null && this.events) this.events.move(this.dragging, this.toMachine(event));
    });
    const stop = () => { this.dragging = null; };
    root.addEventListener('pointerup', stop);
    root.addEventListener('pointercancel', stop);
  }

  /** The machine-frame point under a mouse event. */
  toMachine(event: MouseEvent): Point {
    const matrix = this.world.getScreenCTM();
    if (!matrix) return [0, 0];
    const point = new DOMPoint(event.clientX, event.clientY).matrixTransform(matrix.inverse());
    return [point.x, point.y];
  }

  setMachine(machine: Machine): void {
    const { cell, x0, y0, runs } = machine.workspace;
    this.workspace.setAttribute('d', runs.map(([row, first, last]) =>
      `M${(x0 + first * cell).toFixed(4)} ${(y0 + row * cell).toFixed(4)}` +
      `h${((last - first + 1) * cell).toFixed(4)}v${cell.toFixed(4)}h${(-(last - first + 1) * cell).toFixed(4)}z`).join(''));
    const f = machine.fixture;
    // The base: the plate that carries the boom foot and the boom cylinder's base pin, down to
    // the ground (as the report draws it).
    const back = Math.min(0, f.boom_cylinder_base[0]) - 0.25 * machine.lengths.boom;
    const ground = machine.ground_y;
    this.base.setAttribute('points', points([[0, 0], f.boom_cylinder_base, [f.boom_cylinder_base[0], ground],
      [back, ground], [back, 0]]));
    const left = x0 - cell, right = machine.reach.max_x + 2 * cell;
    const bottom = Math.min(machine.reach.min_y, ground) - 2 * cell;
    const top = machine.reach.max_y + 2 * cell;
    this.ground.setAttribute('x1', String(left));
    this.ground.setAttribute('x2', String(right));
    this.ground.setAttribute('y1', String(ground));
    this.ground.setAttribute('y2', String(ground));
    this.root.setAttribute('viewBox', `${left} ${-top} ${right - left} ${top - bottom}`);
    this.nodeRadius = machine.reach.max_reach / 70;
    this.drawFixture(f);
  }

  drawFixture(p: Fixture): void {
    this.fixture.replaceChildren();
    const line = (cls: string, list: Point[]) => svg('polyline', { class: cls, points: points(list) }, this.fixture);
    line('body boom', [p.boom_foot, p.boom_cylinder_rod, p.arm_cylinder_base, p.arm_pin, p.boom_foot]);
    line('body arm', [p.arm_cylinder_rod, p.bucket_cylinder_base, p.arm_pin, p.rocker_pivot, p.bucket_pin,
      p.arm_pin, p.arm_cylinder_rod]);
    line('body bucket', [p.bucket_pin, p.link_pin, p.tip, p.bucket_pin]);
    line('cylinder boom-cylinder', [p.boom_cylinder_base, p.boom_cylinder_rod]);
    line('cylinder arm-cylinder', [p.arm_cylinder_base, p.arm_cylinder_rod]);
    line('cylinder bucket-cylinder', [p.bucket_cylinder_base, p.rod_eye]);
    line('linkage', [p.rocker_pivot, p.rod_eye, p.link_pin]);
    for (const pin of [p.boom_foot, p.arm_pin, p.bucket_pin, p.rod_eye, p.link_pin, p.rocker_pivot]) {
      svg('circle', { class: 'pin', cx: pin[0], cy: pin[1], r: this.nodeRadius / 3 }, this.fixture);
    }
  }

  setToolPath(path: Point[]): void {
    this.toolPath.setAttribute('points', points(path));
  }

  /** The simulated tip's path, over the planned one. */
  setActualPath(path: Point[]): void {
    this.actualPath.setAttribute('points', points(path));
  }

  setTrail(path: Point[]): void {
    this.trail.setAttribute('points', points(path));
  }

  /** The nodal points, numbered from 0 as in the table; `faulty` ones are marked. */
  setNodes(list: Point[], selected: number | null, faulty: Set<number> = new Set()): void {
    this.nodes.replaceChildren();
    if (list.length > 1) svg('polyline', { class: 'node-line', points: points(list) }, this.nodes);
    list.forEach(([x, y], index) => {
      const circle = svg('circle', {
        class: 'node' + (index === selected ? ' selected' : '') + (faulty.has(index) ? ' faulty' : ''),
        cx: x, cy: y, r: this.nodeRadius, 'data-index': index,
      }, this.nodes);
      svg('title', {}, circle).textContent = `nodal point ${index}: x ${x.toFixed(3)} m, y ${y.toFixed(3)} m`;
      circle.addEventListener('pointerdown', (event) => {
        event.preventDefault();
        this.dragging = index;
        this.pressedNode = true;
        this.root.setPointerCapture(event.pointerId);
        this.events?.select(index);
      });
    });
  }
}
