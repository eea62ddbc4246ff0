// The desk's state, all of it: what is being programmed, by which method, on which machine, what
// the server answered, the hand levers and the animation; with the small helpers every part of the
// page uses. The other modules keep no state of their own.
import type { Machine, PlanAnswer, Point, Schema, SimulateAnswer, Triple } from './api';
import { DRIVES } from './plots';
import type { HandDrive, Recording } from './drive';
import type { FenceBreak } from './fences';

/** The methods the desk has a panel for; the library's other methods (GET /api/schema) are listed, not offered. */
export type Method = 'ptp1' | 'ptp2' | 'teach_in' | 'cpc' | 'cycle';
export const METHOD_LABELS: Record<Method, string> = {
  ptp1: 'PTP1: nodal points in the work space',
  ptp2: 'PTP2: nodal points by moving the fixture',
  teach_in: 'Teach-in: record, then replay',
  cpc: 'CPC: a path at a cutting angle',
  cycle: 'Cycle: trench or slope passes, station by station',
};
export const DESK_METHODS = Object.keys(METHOD_LABELS) as Method[];
/** A value as typed: a number in SI, or text with a unit ("2650 mm"), which the server reads. */
export type Value = number | string;

export interface Fault { kind: string; drive?: string; at: Value; fraction?: Value; offset?: Value }

export interface Ptp1Node { x: Value; y: Value; speed: Value; heading: Value; cutting_angle: Value }

/** The timing modes that take `timing.total_time` (required by proportional and conventional). */
export const TIMED_MODES = ['proportional', 'conventional', 'trapezoid'];

export const state = {
  /** The library's enums (GET /api/schema), read before the first panel is drawn. */
  schema: null as Schema | null,
  machineName: 'exact',
  machine: null as Machine | null,
  method: 'ptp1' as Method,
  /** Keys of a loaded program that the desk does not edit (sample_time, limits, simulation, the fences), sent as loaded. */
  extra: {} as Record<string, unknown>,
  // PTP1 starts at the shortest time the limits allow, corners included (its summary lists the nodes slowed).
  ptp1: { total_time: 'min' as Value, points: [] as Ptp1Node[] },
  ptp2: { points: [] as Triple[], interpolation: 'linear', mode: 'time_optimal', total_time: 10 as Value },
  cpc: {
    type: 'line' as 'line' | 'arc', points: [] as Point[], speed: 0.15 as Value, cutting_angle: 0.3 as Value,
    cutting_angle_step: 0.05 as Value, range: [0, 1.2] as [Value, Value], close_cycle: false,
  },
  /** A work cycle's keys, as in examples/cycle-trench.yaml (one station); `range` is
   * cutting_angle_range, `grade` a slope's only. */
  cycle: {
    kind: 'trench' as 'trench' | 'slope', grade: '-1:3' as Value, depth: 0.5 as Value, depth_per_pass: 0.15 as Value,
    from_x: 2.6 as Value, to_x: 1.6 as Value, clearance: 0.2 as Value, speed: 0.15 as Value, cutting_angle: 0.3 as Value,
    cutting_angle_step: 0.05 as Value, range: [0, 1.2] as [Value, Value], stations: 1 as Value,
    travel: { distance: 1.0 as Value, speed: 0.5 as Value },
  },
  teach: {
    recording: null as Recording | null, decimate: 4, close_cycle: true,
    /** Who recorded it: the simulated drives (plant), the on-screen motion, or a file. */
    source: 'file' as 'plant' | 'screen' | 'file',
  },
  /** Faults injected when simulating (program key `faults`): kind, drive, at and fraction. */
  faults: [] as Fault[],
  selected: null as number | null,
  /** The fences the last plan was refused for crossing, drawn red with its message. */
  fenceBreak: null as FenceBreak | null,
  plan: null as PlanAnswer | null,
  simulation: null as SimulateAnswer | null,
  /** The program of the plan (or simulation) shown, as sent: its tables are downloaded from it. */
  planned: null as object | null,
  /** The levers moving the fixture by hand (PTP2, teach-in), made with the first machine. */
  drive: null as HandDrive | null,
  /** The tip's positions drawn while recording. */
  trail: [] as Point[],
  /** Drawing the fixture as it is moved: the fk request under way, and the latest lengths wanted. */
  pose: { request: null as Promise<void> | null, wanted: null as Triple | null },
  /** The animation frame while the plan plays; null when paused. */
  playing: null as number | null,
  /** The plan or simulation under way, to cancel it; null when none is. */
  running: null as AbortController | null,
};

/** The page's element with this id. */
export const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;

export function element<K extends keyof HTMLElementTagNameMap>(tag: K, attributes: Record<string, string> = {},
  children: (Node | string)[] = []): HTMLElementTagNameMap[K] {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(attributes)) node.setAttribute(key, value);
  node.append(...children);
  return node;
}

/** What a field's text means: a number when it is one, otherwise the text (with its unit). */
export function valueOf(text: string): Value {
  const trimmed = text.trim();
  return trimmed !== '' && Number.isFinite(Number(trimmed)) ? Number(trimmed) : trimmed;
}

export function round(value: number, digits = 4): number {
  return Number(value.toFixed(digits));
}

/** An angle wrapped to (−π, π], as the desk shows every angle it fills in. */
export function wrapAngle(angle: number): number {
  const wrapped = angle - 2 * Math.PI * Math.floor((angle + Math.PI) / (2 * Math.PI));
  return wrapped === -Math.PI ? Math.PI : wrapped;
}

/** A joint machine (one imported from URDF) is driven in joint angles, and has no cylinders,
 * no pump and no simulated plant. */
export function jointMachine(machine: Machine | null = state.machine): boolean {
  return machine?.coordinates === 'joints';
}

/** The unit of the machine's generalized coordinates: cylinder lengths or joint angles. */
export function coordinateUnit(machine: Machine | null = state.machine): 'm' | 'rad' {
  return jointMachine(machine) ? 'rad' : 'm';
}

/** A machine imported from URDF: the desk's joint values, shown and typed, are the URDF's joint
 * positions q (what `/joint_states` shows), not exmo's angles θ (docs/urdf.md). */
export function urdfPositions(machine: Machine | null = state.machine): boolean {
  return jointMachine(machine) && machine?.joint_values === 'urdf';
}

/** What each generalized coordinate is called: the URDF's joint names on an imported machine. */
export function coordinateNames(machine: Machine | null = state.machine): string[] {
  return DRIVES.map((d) => (urdfPositions(machine) ? machine!.joints![d].urdf_joint! : d));
}

/** θ = urdf_sign·q + urdf_offset of drive `drive` on a machine imported from URDF; [1, 0] elsewhere. */
function urdfMapping(drive: number): [number, number] {
  const spec = urdfPositions() ? state.machine!.joints![DRIVES[drive]] : null;
  return spec ? [spec.urdf_sign!, spec.urdf_offset!] : [1, 0];
}

/** A joint value as the desk shows it (q) as exmo's angle θ, for what the library reads in θ. */
export function angleOf(drive: number, value: number): number {
  const [sign, offset] = urdfMapping(drive);
  return sign * value + offset;
}

/** exmo's angle θ of drive `drive` as the desk shows it, q on a machine imported from URDF; a rate
 * (`rate`) only changes sign with the axis. */
export function shownOf(drive: number, angle: number, rate = false): number {
  const [sign, offset] = urdfMapping(drive);
  return rate ? angle / sign : (angle - offset) / sign;
}

/** The range of each generalized coordinate: the strokes, the URDF's limits of q, or the joint
 * limits. */
export function coordinateRanges(machine: Machine): [number, number][] {
  return DRIVES.map((d) => {
    const spec = machine.joints ? machine.joints[d] : undefined;
    if (urdfPositions(machine) && spec) return [spec.urdf_min!, spec.urdf_max!] as [number, number];
    if (jointMachine(machine) && spec) return [spec.min, spec.max] as [number, number];
    const cylinder = machine.cylinders![d];
    return [cylinder.min_length, cylinder.max_length] as [number, number];
  });
}
