// The fixture drawn to scale in the machine frame (x forward, y up, metres): the reachable
// workspace shaded, the ground and base, the bodies, the three cylinders and the bucket linkage,
// the program's fences hatched, the planned tool path and the nodal points, which the mouse places
// and drags.
import type { FenceApproach, Fixture, Machine, Point } from './api';
import type { Fence, FenceBreak } from './fences';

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

/** A region of the picture in the SVG's user units (x right, y down: y is −y of the machine). */
interface Box { x: number; y: number; w: number; h: number }

/** A round step for ticks: 1, 2 or 5 times a power of ten, about `span` / `count`. */
function tickStep(span: number, count: number): number {
  const raw = span / count, power = 10 ** Math.floor(Math.log10(raw));
  return [1, 2, 5, 10].map((m) => m * power).find((step) => step >= raw) ?? 10 * power;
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
  private readonly smoothing: SVGFEGaussianBlurElement;
  private readonly ground: SVGLineElement;
  private readonly fences: SVGGElement;
  /** The hatching's tiles, in metres: the fences', and a crossed fence's. */
  private readonly hatches: SVGPatternElement[];
  private readonly base: SVGPolygonElement;
  private readonly toolPath: SVGPolylineElement;
  private readonly trail: SVGPolylineElement;
  private readonly actualPath: SVGPolylineElement;
  private readonly fixture: SVGGElement;
  private readonly nodes: SVGGElement;
  /** Not flipped, so that text reads: the axes, their ticks and the nodes' numbers. */
  private readonly axes: SVGGElement;
  private readonly labels: SVGGElement;
  /** The fences' names beside them and a crossed fence's message, upright. */
  private readonly fenceLabels: SVGGElement;
  private fenceList: (Fence | null)[] = [];
  private fenceBreak: FenceBreak | null = null;
  /** The plan's closest approach to each fence, ringed, by the fence's index. */
  private readonly approachRings: SVGGElement;
  private approaches: (FenceApproach | null)[] = [];
  private reach = 1;
  /** Under everything in the machine frame: the grid lines of the axes. */
  private readonly gridLines: SVGGElement;
  private nodeRadius = 0.05;
  /** A joint machine (imported from URDF) has links and no cylinders or bucket linkage. */
  private links = false;
  /** The machine's whole picture, and the part shown (zoomed and panned). */
  private home: Box = { x: -1, y: -1, w: 2, h: 2 };
  private box: Box = { x: -1, y: -1, w: 2, h: 2 };
  private nodeList: Point[] = [];
  private toolPathPoints: Point[] = [];
  private panning: { x: number; y: number; box: Box } | null = null;
  /** A pan ends in a click on the picture, which must not add a point. */
  private panned = false;
  private dragging: number | null = null;
  /** A press on a nodal point ends in a click on the picture, which must not add a point. */
  private pressedNode = false;
  events: NodeEvents | null = null;

  constructor(private readonly root: SVGSVGElement) {
    // y points up in the machine frame and down on the screen.
    this.world = svg('g', { transform: 'scale(1,-1)' }, root);
    // The workspace's grid cells, smoothed: blurred by about a cell and cut at half opacity, which
    // rounds the cells' steps and drops lone cells at the edge.
    const defs = svg('defs', {}, root);
    const filter = svg('filter', { id: 'smooth-workspace', 'color-interpolation-filters': 'sRGB' }, defs);
    this.smoothing = svg('feGaussianBlur', { stdDeviation: 0.03 }, filter);
    svg('feComponentTransfer', {}, filter).append(svg('feFuncA', { type: 'discrete', tableValues: '0 1' }));
    this.workspace = svg('path', { class: 'workspace', filter: 'url(#smooth-workspace)' }, this.world);
    this.gridLines = svg('g', { class: 'grid-lines' }, this.world);
    this.ground = svg('line', { class: 'ground' }, this.world);
    // Diagonal strokes, sized to the machine in setMachine.
    this.hatches = ['fence-hatch', 'fence-hatch-crossed'].map((id) => {
      const pattern = svg('pattern', { id, patternUnits: 'userSpaceOnUse', width: 0.05, height: 0.05,
        patternTransform: 'rotate(45)' }, defs);
      svg('line', { class: id, x1: 0, y1: 0, x2: 0, y2: 0.05 }, pattern);
      return pattern;
    });
    this.fences = svg('g', { class: 'fences' }, this.world);
    this.base = svg('polygon', { class: 'base' }, this.world);
    this.toolPath = svg('polyline', { class: 'tool-path' }, this.world);
    this.trail = svg('polyline', { class: 'trail' }, this.world);
    this.actualPath = svg('polyline', { class: 'actual-path' }, this.world);
    this.fixture = svg('g', { class: 'fixture' }, this.world);
    this.approachRings = svg('g', { class: 'fence-approaches' }, this.world);
    this.nodes = svg('g', { class: 'nodes' }, this.world);
    this.axes = svg('g', { class: 'axes' }, root);
    this.labels = svg('g', { class: 'node-labels' }, root);
    this.fenceLabels = svg('g', { class: 'fence-labels' }, root);
    root.addEventListener('click', (event) => {
      if (this.pressedNode || this.panned) {
        this.pressedNode = false;
        this.panned = false;
        return;
      }
      if (this.events && !(event.target as Element).closest('.node')) this.events.add(this.toMachine(event));
    });
    // Shift-drag (or the middle button) pans; the wheel zooms about the pointer.
    root.addEventListener('pointerdown', (event) => {
      if (!(event.shiftKey || event.button === 1) || (event.target as Element).closest('.node')) return;
      event.preventDefault();
      this.panned = true;
      this.panning = { x: event.clientX, y: event.clientY, box: { ...this.box } };
      root.setPointerCapture(event.pointerId);
    });
    root.addEventListener('pointermove', (event) => {
      if (this.panning) {
        const perPixel = this.unitsPerPixel();
        const dx = (event.clientX - this.panning.x) * perPixel, dy = (event.clientY - this.panning.y) * perPixel;
        this.show({ ...this.panning.box, x: this.panning.box.x - dx, y: this.panning.box.y - dy });
        return;
      }
      if (this.dragging !== null && this.events) this.events.move(this.dragging, this.toMachine(event));
    });
    root.addEventListener('wheel', (event) => {
      event.preventDefault();
      const [x, y] = this.toMachine(event);
      this.zoom(Math.exp(event.deltaY * 0.0015), [x, -y]);
    }, { passive: false });
    new ResizeObserver(() => this.drawAxes()).observe(root);
    const stop = () => { this.dragging = null; this.panning = null; };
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
    this.smoothing.setAttribute('stdDeviation', String(cell));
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
    // The ground goes on however far the view is panned or zoomed out.
    this.ground.setAttribute('x1', String(left - 100 * machine.reach.max_reach));
    this.ground.setAttribute('x2', String(right + 100 * machine.reach.max_reach));
    this.ground.setAttribute('y1', String(ground));
    this.ground.setAttribute('y2', String(ground));
    this.home = { x: left, y: -top, w: right - left, h: top - bottom };
    this.nodeRadius = machine.reach.max_reach / 70;
    this.reach = machine.reach.max_reach;
    const tile = this.reach / 80;
    for (const pattern of this.hatches) {
      pattern.setAttribute('width', String(tile));
      pattern.setAttribute('height', String(tile));
      pattern.querySelector('line')!.setAttribute('y2', String(tile));
    }
    this.drawFences();
    this.links = machine.coordinates === 'joints';
    this.show(this.home);
    this.drawFixture(f);
  }

  drawFixture(p: Fixture): void {
    this.fixture.replaceChildren();
    const line = (cls: string, list: Point[]) => svg('polyline', { class: cls, points: points(list) }, this.fixture);
    if (this.links) {
      line('link boom', [p.boom_foot, p.arm_pin]);
      line('link arm', [p.arm_pin, p.bucket_pin]);
      line('link bucket', [p.bucket_pin, p.tip]);
      for (const pin of [p.boom_foot, p.arm_pin, p.bucket_pin]) {
        svg('circle', { class: 'pin', cx: pin[0], cy: pin[1], r: this.nodeRadius / 3 }, this.fixture);
      }
      return;
    }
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
    this.toolPathPoints = path;
    this.toolPath.setAttribute('points', points(path));
  }

  /** Zooms by `factor` (< 1 closer) about `centre` (user units; the middle by default). */
  zoom(factor: number, centre?: Point): void {
    const b = this.box;
    const [cx, cy] = centre ?? [b.x + b.w / 2, b.y + b.h / 2];
    const w = Math.min(Math.max(b.w * factor, this.home.w / 50), this.home.w * 20);
    const scale = w / b.w;
    this.show({ x: cx - (cx - b.x) * scale, y: cy - (cy - b.y) * scale, w, h: b.h * scale });
  }

  /** Shows the whole machine and every nodal point and tool path point, however far out. */
  fit(): void {
    const all: Point[] = [...this.nodeList, ...this.toolPathPoints].map(([x, y]) => [x, -y]);
    let { x, y, w, h } = this.home;
    for (const [px, py] of all) {
      const margin = 0.08 * this.home.w;
      const right = Math.max(x + w, px + margin), bottom = Math.max(y + h, py + margin);
      x = Math.min(x, px - margin);
      y = Math.min(y, py - margin);
      w = right - x;
      h = bottom - y;
    }
    this.show({ x, y, w, h });
  }

  /** How much of the machine is shown, as a share of its whole picture's width (1: all of it). */
  zoomLevel(): number {
    return this.home.w / this.box.w;
  }

  private show(box: Box): void {
    this.box = box;
    this.root.setAttribute('viewBox', `${box.x} ${box.y} ${box.w} ${box.h}`);
    this.drawAxes();
    this.drawLabels();
    this.drawFenceLabels();
  }

  /** User units per screen pixel (the viewBox is fitted inside the element, centred). */
  private unitsPerPixel(): number {
    const width = this.root.clientWidth || 1, height = this.root.clientHeight || 1;
    return Math.max(this.box.w / width, this.box.h / height);
  }

  /** The region the element shows, which is wider or taller than the viewBox. */
  private visible(): Box {
    const perPixel = this.unitsPerPixel();
    const w = (this.root.clientWidth || 1) * perPixel, h = (this.root.clientHeight || 1) * perPixel;
    return { x: this.box.x - (w - this.box.w) / 2, y: this.box.y - (h - this.box.h) / 2, w, h };
  }

  /** Grid lines every round step, labelled in metres along the bottom and left edges, the axis
   * names, and a scale bar of one step. */
  private drawAxes(): void {
    const v = this.visible();
    const font = 13 * this.unitsPerPixel();
    const step = tickStep(Math.min(v.w, v.h), 6);
    const digits = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
    this.axes.replaceChildren();
    this.gridLines.replaceChildren();
    const grid = (x1: number, y1: number, x2: number, y2: number, origin: boolean) =>
      svg('line', { class: origin ? 'grid origin' : 'grid', x1, y1: -y1, x2, y2: -y2 }, this.gridLines);
    const text = (x: number, y: number, label: string, anchor: string, cls = 'tick-label') =>
      (svg('text', { x, y, 'font-size': font, 'text-anchor': anchor, class: cls }, this.axes).textContent = label);
    for (let x = Math.ceil(v.x / step) * step; x <= v.x + v.w; x += step) {
      grid(x, v.y, x, v.y + v.h, Math.abs(x) < step / 2);
      text(x, v.y + v.h - 0.4 * font, (Math.abs(x) < step / 2 ? 0 : x).toFixed(digits), 'middle');
    }
    for (let y = Math.ceil(v.y / step) * step; y <= v.y + v.h; y += step) {
      grid(v.x, y, v.x + v.w, y, Math.abs(y) < step / 2);
      text(v.x + 0.4 * font, y - 0.3 * font, (Math.abs(y) < step / 2 ? 0 : -y).toFixed(digits), 'start');
    }
    text(v.x + v.w - 0.5 * font, v.y + v.h - 1.6 * font, 'x [m]', 'end', 'axis-label');
    text(v.x + 0.5 * font, v.y + 1.4 * font, 'y [m]', 'start', 'axis-label');
    // The scale bar, top right.
    const right = v.x + v.w - font, top = v.y + 1.2 * font;
    svg('line', { class: 'scale-bar', x1: right - step, x2: right, y1: top, y2: top }, this.axes);
    text(right - step / 2, top + 1.3 * font, `${step.toFixed(digits)} m`, 'middle', 'scale-label');
  }

  /** The nodal points' numbers beside them, upright. */
  private drawLabels(): void {
    this.labels.replaceChildren();
    const font = 13 * this.unitsPerPixel();
    this.nodeList.forEach(([x, y], index) => {
      svg('text', { x: x + this.nodeRadius * 1.1, y: -y - this.nodeRadius * 1.1, 'font-size': font,
        class: 'node-number', 'data-index': index }, this.labels).textContent = String(index);
    });
  }

  /** The program's fences by index (null: one that cannot be read), those a refused plan crossed
   * marked with its message. */
  setFences(fences: (Fence | null)[], broken: FenceBreak | null): void {
    this.fenceList = fences;
    this.fenceBreak = broken;
    this.drawFences();
    this.drawFenceLabels();
  }

  /** The plan's closest approach to each fence, as a ring on the part's nearest point. */
  setApproaches(approaches: (FenceApproach | null)[]): void {
    this.approaches = approaches;
    this.approachRings.replaceChildren();
    for (const approach of approaches) {
      if (approach) {
        svg('circle', { class: 'fence-approach', cx: approach.point[0], cy: approach.point[1], r: this.nodeRadius * 0.8 },
          this.approachRings);
      }
    }
    this.drawFenceLabels();
  }

  /** A ceiling, floor or wall as its line and a hatched band beyond it, a zone as a hatched
   * polygon; a crossed one in red. */
  private drawFences(): void {
    this.fences.replaceChildren();
    const far = 100 * this.reach, band = this.reach / 25;
    this.fenceList.forEach((fence, index) => {
      if (!fence) return;
      const crossed = this.fenceBreak?.crossed.includes(index) ?? false;
      const group = svg('g', { class: 'fence ' + fence.type + (crossed ? ' crossed' : ''), 'data-index': index }, this.fences);
      const fill = `url(#${crossed ? 'fence-hatch-crossed' : 'fence-hatch'})`;
      if (fence.type === 'zone') {
        svg('polygon', { class: 'fence-area', points: points(fence.polygon), fill }, group);
        return;
      }
      const vertical = fence.type === 'front_wall' || fence.type === 'cab_wall';
      // Beyond: above a ceiling, below a floor, past a front wall, behind a cab wall.
      const beyond = fence.type === 'ceiling' || fence.type === 'front_wall' ? band : -band;
      const from = Math.min(fence.level, fence.level + beyond);
      svg('rect', vertical ? { class: 'fence-area', x: from, y: -far, width: band, height: 2 * far, fill }
        : { class: 'fence-area', x: -far, y: from, width: 2 * far, height: band, fill }, group);
      svg('line', vertical ? { class: 'fence-line', x1: fence.level, x2: fence.level, y1: -far, y2: far }
        : { class: 'fence-line', x1: -far, x2: far, y1: fence.level, y2: fence.level }, group);
    });
  }

  /** Each fence's name beside it, on the allowed side, and beside the deepest crossed one the
   * refused plan's message, wrapped. */
  private drawFenceLabels(): void {
    this.fenceLabels.replaceChildren();
    const v = this.visible(), font = 13 * this.unitsPerPixel();
    this.approaches.forEach((approach, index) => {
      if (!approach) return;
      svg('text', { x: approach.point[0] + this.nodeRadius * 1.2, y: -approach.point[1] + 0.35 * font, 'font-size': font,
        class: 'fence-approach-label' }, this.fenceLabels).textContent =
        `fences[${index}]: ${approach.part} ${approach.clearance.toFixed(3)} m at ${approach.t.toFixed(2)} s`;
    });
    this.fenceList.forEach((fence, index) => {
      if (!fence) return;
      let x: number, y: number, anchor = 'start';
      if (fence.type === 'zone') {
        x = Math.min(...fence.polygon.map((p) => p[0]));
        y = -Math.max(...fence.polygon.map((p) => p[1])) - 0.4 * font;
      } else if (fence.type === 'ceiling' || fence.type === 'floor') {
        x = v.x + 3 * font;
        y = -fence.level + (fence.type === 'ceiling' ? 1.2 * font : -0.4 * font);
      } else {
        x = fence.level + (fence.type === 'front_wall' ? -0.4 * font : 0.4 * font);
        y = v.y + 3 * font;
        anchor = fence.type === 'front_wall' ? 'end' : 'start';
      }
      const crossed = this.fenceBreak?.crossed.includes(index) ?? false;
      const label = svg('text', { x, y, 'font-size': font, 'text-anchor': anchor, 'data-index': index,
        class: 'fence-label' + (crossed ? ' crossed' : '') }, this.fenceLabels);
      label.textContent = `fences[${index}]`;
      if (index !== this.fenceBreak?.crossed[0]) return;
      // About 44 characters a line, broken between words, from the label's left but inside the
      // picture (a character is about 0.56 em wide).
      const lines = this.fenceBreak.message.split(' ').reduce<string[]>((out, word) => {
        if (out.length && (out[out.length - 1] + ' ' + word).length <= 44) out[out.length - 1] += ' ' + word;
        else out.push(word);
        return out;
      }, []);
      const width = 0.56 * font * Math.max(...lines.map((line) => line.length));
      const left = anchor === 'end' ? x - 0.56 * font * label.textContent.length : x;
      const mx = Math.max(v.x + 0.5 * font, Math.min(left, v.x + v.w - width - 0.5 * font));
      // Under a zone, so as not to hide it; under the label of a line.
      const my = fence.type === 'zone' ? -Math.min(...fence.polygon.map((p) => p[1])) + 1.3 * font : y + 1.3 * font;
      const message = svg('text', { x: mx, y: my, 'font-size': font, class: 'fence-message' }, this.fenceLabels);
      lines.forEach((text, k) => {
        svg('tspan', { x: mx, dy: k === 0 ? 0 : 1.2 * font }, message).textContent = text;
      });
    });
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
    this.nodeList = list;
    this.drawLabels();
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
