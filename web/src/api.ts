// The JSON API of `exmo serve` (docs/web.md): typed calls, and the error the server names.
import type { Units } from './quantity';

export type Triple = [number, number, number];
export type Point = [number, number];

/** Every pin of the fixture in the machine frame (m), as the server solves them. */
export interface Fixture {
  boom_foot: Point; arm_pin: Point; bucket_pin: Point; tip: Point;
  boom_cylinder_base: Point; boom_cylinder_rod: Point;
  arm_cylinder_base: Point; arm_cylinder_rod: Point;
  bucket_cylinder_base: Point; rocker_pivot: Point; rod_eye: Point; link_pin: Point;
}

export interface Pose {
  /** The URDF's joint positions q on a machine imported from URDF (`joint_values` "urdf", named by
   * `joint_names`), exmo's joint angles θ elsewhere ("angles"). */
  joints: Triple; joint_values: 'urdf' | 'angles'; joint_names?: [string, string, string];
  tip: Point; bucket_angle: number; cylinders: Triple; fixture: Fixture;
}

export interface CylinderSpec {
  min_length: number; max_length: number; piston_area: number; annulus_area: number;
}

export interface JointSpec {
  min: number; max: number; max_speed: number; max_acceleration?: number;
  /** On a machine imported from URDF: its joint, θ = urdf_sign·q + urdf_offset with q the URDF's
   * position, and the URDF's own limits of q. */
  urdf_joint?: string; urdf_sign?: number; urdf_offset?: number; urdf_min?: number; urdf_max?: number;
}

export interface Machine {
  name: string;
  source: string;
  /** What the machine is driven in: cylinder lengths (m), or joint angles (rad) on a machine
   * imported from URDF, which has `joints` and no cylinders, hydraulics or plant. */
  coordinates: 'cylinders' | 'joints';
  /** rad, the teeth direction relative to the bucket's x axis. */
  teeth_angle: number;
  ground_y: number;
  lengths: PerDrive;
  cylinders?: { boom: CylinderSpec; arm: CylinderSpec; bucket: CylinderSpec };
  joints?: { boom: JointSpec; arm: JointSpec; bucket: JointSpec };
  /** "urdf" when programs give the joints as the URDF's positions q, "angles" when as θ. */
  joint_values?: 'urdf' | 'angles';
  reach: { max_reach: number; max_x: number; min_y: number; max_y: number };
  bucket_angle: { min: number; max: number };
  hydraulics?: { pump_flow: number; max_speed: Triple; max_acceleration: Triple };
  /** Grid cells the tip reaches: runs [row, first column, last column] of `cell`-sized squares. */
  workspace: { cell: number; x0: number; y0: number; runs: Triple[] };
  /** The simulated valves (absent when the machine cannot be simulated). */
  plant?: { valve_flow: Triple; extend_area: Triple; retract_area: Triple; valve_dead_band: number };
  fixture: Fixture;
}

export interface PerDrive { boom: number; arm: number; bucket: number }

export interface Summary {
  method: string; machine: string; timing: string; path: string; space: 'cylinders' | 'joints';
  duration: number; samples: number; sample_time: number;
  peak_speeds: PerDrive; peak_pump_flow: number;
  limits: { pump_flow: number; max_speed: PerDrive };
  warnings: string[];
  notes: string[];
}

export interface PlanAnswer {
  summary: Summary;
  /** The charts at 2,000 instants at most (the whole table is `api.table('setpoints.csv', …)`). */
  plot: {
    series: {
      t: number[];
      cylinders: Record<'boom' | 'arm' | 'bucket', number[]>;
      cylinder_rates: Record<'boom' | 'arm' | 'bucket', number[]>;
      pump_flow_l_min: number[];
      cutting_angle_deg: number[];
    };
    tool_path: [number[], number[]];
    limits: { pump_flow_l_min: number };
    /** The program's fences, each with its closest approach (docs/fences.md). */
    fences?: { approach?: FenceApproach }[];
  };
  animation: { t: number[]; fixture: Fixture[] };
}

/** Where a plan came nearest a fence: the guarded part, its clearance (m), when (s), and the
 * part's point nearest the fence (m). */
export interface FenceApproach { part: string; clearance: number; t: number; point: Point }

export interface SimEvent { time: number; kind: string; detail: string }

export interface SimulateAnswer extends PlanAnswer {
  /** metrics.json, as `exmo simulate` writes it. */
  metrics: {
    rms_error: PerDrive; max_error: PerDrive; path_deviation_max: number; peak_pump_flow: number;
    flow_sharing: { periods: number; min_ratio: number };
    settling_time?: number | null;
    stopped: boolean;
    stop_time?: number | null;
    missed_end?: { drive: string; distance: number; limit: number } | null;
    events: SimEvent[];
  };
  /** The closed loop's runs at 2,000 instants at most (tracking.csv is `api.table`'s). */
  simulation: {
    t: number[];
    set_point: Record<'boom' | 'arm' | 'bucket', number[]>;
    actual: Record<'boom' | 'arm' | 'bucket', number[]>;
    command: Record<'boom' | 'arm' | 'bucket', number[]>;
    tool_path: [number[], number[]];
  };
}

/** An error answer's body: `{"error": {message, kind, key, line}}` (docs/web.md). */
export interface ErrorBody {
  /** The one line the CLI prints for the same input. */
  message: string;
  /** exmo::Error's kind (`key`, `value`, `unreachable`, `limit`, …); null when the input is not at fault. */
  kind: string | null;
  /** The key path of the input at fault from the request's root (`program.points[1].x`); null when none. */
  key: string | null;
  /** The line the message names; null when not known. */
  line: number | null;
}

/** An answer with an error: its message, as the CLI would print it, its kind and the key at fault. */
export class ApiError extends Error {
  readonly kind: string | null;
  readonly key: string | null;
  readonly line: number | null;
  constructor(readonly status: number, body: ErrorBody) {
    super(body.message);
    this.kind = body.kind;
    this.key = body.key;
    this.line = body.line;
  }
}

/** The enums a program uses, as the library names them, and its units (`GET /api/schema`). */
export interface Schema {
  methods: string[];
  timing_modes: string[];
  interpolations: string[];
  spaces: string[];
  fault_kinds: string[];
  drives: string[];
  error_kinds: { name: string; infeasible: boolean }[];
  units: Units;
}

/** What the desk says when the server does not answer at all (stopped, or the network down). */
export const UNREACHABLE = 'server unreachable: exmo serve does not answer (is it still running?); ' +
  'nothing was planned';

async function call<T>(method: 'GET' | 'POST', path: string, body?: unknown, signal?: AbortSignal): Promise<T> {
  let response: Response;
  try {
    response = await fetch(path, {
      method,
      headers: body === undefined ? {} : { 'Content-Type': 'application/json' },
      body: body === undefined ? undefined : JSON.stringify(body),
      signal,
    });
  } catch (failure) {
    if (signal?.aborted) throw failure;
    throw new ApiError(0, { message: UNREACHABLE, kind: null, key: null, line: null });
  }
  const answer = await response.json().catch(() => null);
  if (!response.ok || answer === null) {
    throw new ApiError(response.status, answer?.error ??
      { message: `the server answered ${response.status} ${response.statusText} without a readable body`, kind: null, key: null, line: null });
  }
  return answer as T;
}

/** A table as `exmo plan` or `exmo simulate` writes it, streamed by the server as CSV: a long
 * plan's table would make its JSON answer too large to build. */
async function table(name: 'setpoints.csv' | 'tracking.csv', program: object): Promise<string> {
  const path = name === 'setpoints.csv' ? '/api/plan/setpoints.csv' : '/api/simulate/tracking.csv';
  let response: Response;
  try {
    response = await fetch(path, {
      method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify({ program }),
    });
  } catch {
    throw new ApiError(0, { message: UNREACHABLE, kind: null, key: null, line: null });
  }
  if (!response.ok) {
    const answer = await response.json().catch(() => null);
    throw new ApiError(response.status, answer?.error ??
      { message: `the server answered ${response.status} ${response.statusText} without a readable body`, kind: null, key: null, line: null });
  }
  return response.text();
}

export const api = {
  schema: () => call<Schema>('GET', '/api/schema'),
  machines: () => call<string[]>('GET', '/api/machines'),
  machine: (name: string) => call<Machine>('GET', '/api/machines/' + encodeURIComponent(name)),
  /** The pose at `coordinates`: cylinder lengths, or a joint machine's joint values (the URDF's
   * positions q on a machine imported from URDF). */
  fk: (machine: string, space: 'cylinders' | 'joints', coordinates: Triple) =>
    call<Pose>('POST', '/api/fk', { machine, [space]: coordinates }),
  ik: (machine: string, tip: Point, bucket_angle: number) =>
    call<Pose>('POST', '/api/ik', { machine, tip, bucket_angle }),
  /** The bucket angles [low, high] (rad) at which the tip can be at a point. */
  reach: (machine: string, tip: Point) =>
    call<{ bucket_angles: Point[] }>('POST', '/api/reach', { machine, tip }),
  /** The operator's levers drive the simulated valves from `start`; the sensors' recording. */
  teach: (machine: string, start: Triple, levers: object) =>
    call<{ recording: { t: number[]; boom: number[]; arm: number[]; bucket: number[] }; tool_path: [number[], number[]] }>(
      'POST', '/api/teach', { machine, start, levers }),
  plan: (program: object, signal?: AbortSignal) => call<PlanAnswer>('POST', '/api/plan', { program }, signal),
  simulate: (program: object, signal?: AbortSignal) =>
    call<SimulateAnswer>('POST', '/api/simulate', { program }, signal),
  table,
};
