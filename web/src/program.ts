// The program the desk sends and saves, in the program file's schema (docs/formats.md), and the
// files it loads: a program (YAML or JSON) or a teach-in recording (CSV).
import type { Point, Triple } from './api';
import type { Recording } from './drive';
import { readCsvColumns } from './csv';
import { travels } from './cycle';
import { DESK_METHODS, jointMachine, round, state, TIMED_MODES, type Fault, type Method, type Value } from './desk';

/** The program being edited, as `POST /api/plan` takes it and as the YAML download holds it. */
export function program(): Record<string, unknown> {
  const base: Record<string, unknown> = { machine: state.machineName, method: state.method, ...state.extra };
  if (state.faults.length) base.faults = state.faults;
  switch (state.method) {
    case 'ptp1':
      return { ...base, total_time: state.ptp1.total_time, points: state.ptp1.points };
    case 'ptp2': {
      const timing: Record<string, Value> = { mode: state.ptp2.mode };
      if (TIMED_MODES.includes(state.ptp2.mode)) timing.total_time = state.ptp2.total_time;
      return { ...base, space: space(), points: state.ptp2.points, interpolation: state.ptp2.interpolation, timing };
    }
    case 'cpc':
      return {
        ...base, path: cpcPath(), speed: state.cpc.speed, cutting_angle: state.cpc.cutting_angle,
        cutting_angle_step: state.cpc.cutting_angle_step, cutting_angle_range: state.cpc.range,
        close_cycle: state.cpc.close_cycle,
      };
    case 'teach_in':
      return {
        ...base, space: space(), recording: state.teach.recording ?? { t: [], boom: [], arm: [], bucket: [] },
        decimate: state.teach.decimate, close_cycle: state.teach.close_cycle,
      };
    case 'cycle': {
      const c = state.cycle;
      return {
        ...base, kind: c.kind, ...(c.kind === 'slope' ? { grade: c.grade } : {}), depth: c.depth,
        depth_per_pass: c.depth_per_pass, from_x: c.from_x, to_x: c.to_x, clearance: c.clearance, speed: c.speed,
        cutting_angle: c.cutting_angle, cutting_angle_step: c.cutting_angle_step, cutting_angle_range: c.range,
        stations: c.stations, ...(travels() ? { travel: c.travel } : {}),
      };
    }
  }
}

/** The space the desk's poses and recordings are in: the machine's own coordinates. */
function space(): 'cylinders' | 'joints' {
  return jointMachine() ? 'joints' : 'cylinders';
}

/** CPC's path from its points: a line through two, or the arc through three (start, on, end). */
function cpcPath(): Record<string, unknown> {
  const p = state.cpc.points;
  if (state.cpc.type === 'line' || p.length < 3) {
    return { type: 'line', from: p[0] ?? [0, 0], to: p[1] ?? p[0] ?? [0, 0] };
  }
  const [a, b, c] = p;
  const d = 2 * (a[0] * (b[1] - c[1]) + b[0] * (c[1] - a[1]) + c[0] * (a[1] - b[1]));
  const sq = (q: Point) => q[0] * q[0] + q[1] * q[1];
  const cx = (sq(a) * (b[1] - c[1]) + sq(b) * (c[1] - a[1]) + sq(c) * (a[1] - b[1])) / d;
  const cy = (sq(a) * (c[0] - b[0]) + sq(b) * (a[0] - c[0]) + sq(c) * (b[0] - a[0])) / d;
  const angle = (q: Point) => Math.atan2(q[1] - cy, q[0] - cx);
  const ccw = (from: number, to: number) => ((to - from) % (2 * Math.PI) + 2 * Math.PI) % (2 * Math.PI);
  const start = angle(a);
  // Counter-clockwise from the start if that passes the middle point before the end.
  const sweep = ccw(start, angle(b)) < ccw(start, angle(c)) ? ccw(start, angle(c)) : ccw(start, angle(c)) - 2 * Math.PI;
  return {
    type: 'arc', center: [round(cx), round(cy)], radius: round(Math.hypot(a[0] - cx, a[1] - cy)),
    from_angle: round(start), to_angle: round(start + sweep),
  };
}

export function parseRecordingCsv(text: string): Recording {
  const c = readCsvColumns(text, ['t', 'boom', 'arm', 'bucket'], 'recording');
  return { t: c.t, boom: c.boom, arm: c.arm, bucket: c.bucket };
}

/** Fills the desk from a program file's keys; what it cannot show is said, and what it does not
 * edit is kept as loaded. Returns the machine the program names, for the caller to select. */
export function applyProgram(file: Record<string, unknown>): string | null {
  const method = file.method as Method;
  if (!DESK_METHODS.includes(method)) {
    const [last, ...others] = [...DESK_METHODS].reverse();
    throw new Error(`method: the desk edits ${others.reverse().join(', ')} and ${last} programs, not '${String(file.method)}'`);
  }
  const { machine, method: _method, sample_time, limits, faults, simulation, fences, fence_margin, guard, ...rest } = file;
  void _method;
  state.extra = {};
  // The fences are drawn on the picture (a list; a fences file is the server's to read) and sent as loaded.
  for (const [key, value] of Object.entries({ fences, fence_margin, guard })) if (value !== undefined) state.extra[key] = value;
  if (simulation !== undefined) state.extra.simulation = simulation;
  state.faults = Array.isArray(faults) ? faults as Fault[] : [];
  if (sample_time !== undefined) state.extra.sample_time = sample_time;
  if (limits !== undefined) state.extra.limits = limits;
  const p = rest as Record<string, any>;
  if (method === 'ptp1') {
    state.ptp1 = { total_time: p.total_time, points: p.points };
  } else if (method === 'ptp2') {
    if (!['cylinders', 'joints'].includes(p.space ?? 'cylinders')) throw new Error(`space: '${p.space}' is not a space`);
    state.ptp2 = { points: p.points as Triple[], interpolation: p.interpolation ?? 'linear', mode: p.timing?.mode ?? 'time_optimal',
      total_time: p.timing?.total_time ?? 10 };
  } else if (method === 'cpc') {
    const path = p.path ?? {};
    const points: Point[] = path.type === 'line' ? [path.from, path.to]
      : path.type === 'arc' ? [0, 0.5, 1].map((share) => {
        const angle = path.from_angle + share * (path.to_angle - path.from_angle);
        return [round(path.center[0] + path.radius * Math.cos(angle), 4), round(path.center[1] + path.radius * Math.sin(angle), 4)] as Point;
      }) : [];
    if (points.length === 0) throw new Error(`path.type: the desk edits line and arc paths, not '${path.type}'`);
    state.cpc = { type: path.type, points, speed: p.speed, cutting_angle: p.cutting_angle,
      cutting_angle_step: p.cutting_angle_step ?? 0.05, range: p.cutting_angle_range ?? [0, 1.2], close_cycle: !!p.close_cycle };
  } else if (method === 'cycle') {
    // The library's defaults for the keys left out; no cutting_angle_range holds δ₀ throughout.
    state.cycle = { kind: p.kind, grade: p.grade ?? state.cycle.grade, depth: p.depth, depth_per_pass: p.depth_per_pass,
      from_x: p.from_x, to_x: p.to_x, clearance: p.clearance ?? 0.2, speed: p.speed, cutting_angle: p.cutting_angle,
      cutting_angle_step: p.cutting_angle_step ?? 0.05, range: p.cutting_angle_range ?? [p.cutting_angle, p.cutting_angle],
      stations: p.stations ?? 1, travel: p.travel ?? state.cycle.travel };
  } else {
    if (typeof p.recording === 'string') {
      throw new Error(`recording: '${p.recording}' is a file; load the CSV itself, or a program with the recording inline`);
    }
    state.teach = { recording: p.recording, decimate: p.decimate ?? 1, close_cycle: !!p.close_cycle, source: 'file' };
  }
  state.method = method;
  return typeof machine === 'string' ? machine : null;
}
