// exmo's desk: choose a machine and a programming method, set the nodal points on the picture
// of the fixture, in a table or by moving the fixture, plan (or simulate) on the server, then
// watch the plan: the tool path, the fixture animated along it, and the runs plotted against time.
// The state is desk.ts's, the program it makes program.ts's; this file is the page.
import YAML from 'yaml';
import { api, ApiError, type PlanAnswer, type Point, type SimulateAnswer, type Triple } from './api';
import { HandDrive, LEVER_KEYS, type Session } from './drive';
import { Charts, DRIVES, DRIVE_COLORS } from './plots';
import {
  $, CORNER_SPEED, CORNER_TURN, element, FAULT_KINDS, numeric, round, state, TIMING_MODES, valueOf, type Method, type Value,
} from './desk';
import { applyProgram, parseRecordingCsv, program } from './program';
import { FixtureView } from './view';
import './style.css';

const view = new FixtureView($<HTMLElement>('view') as unknown as SVGSVGElement);
const charts = new Charts($('charts'));
const panel = $<HTMLDivElement>('method-panel');
let drive: HandDrive | null = null;

/** A text field bound to a value; `key` is the program key the server names in its errors. */
function field(key: string, value: Value, set: (value: Value) => void, label?: string): HTMLElement {
  const input = element('input', { type: 'text', inputmode: 'decimal', 'data-key': key, value: String(value), size: '7' });
  input.addEventListener('change', () => { set(valueOf(input.value)); redrawNodes(); });
  return label ? element('label', {}, [label + ' ', input]) : input;
}

// ---- Errors next to the input that caused them ----

function clearErrors(): void {
  for (const node of document.querySelectorAll('.field-error')) node.remove();
  for (const node of document.querySelectorAll('.has-error')) node.classList.remove('has-error');
  const general = $('plan-error');
  general.hidden = true;
  general.textContent = '';
}

/** The input a message is about: the longest program key it names (or names a part of), or the
 * node it is nearest. */
function inputOf(message: string): HTMLElement | null {
  const keyed = [...panel.querySelectorAll<HTMLElement>('[data-key]')]
    .map((node) => node.dataset.key!).filter((key) => key !== '')
    .sort((a, b) => b.length - a.length);
  const escaped = (key: string) => key.replace(/[.[\]]/g, (c) => '\\' + c);
  for (const key of keyed) {
    // The key itself, or a key inside it (recording.bucket[12] is about `recording`).
    if (new RegExp('(^|[\\s:])' + escaped(key) + '([:\\s.[]|$)').test(message)) {
      return panel.querySelector<HTMLElement>(`[data-key="${key}"]`);
    }
  }
  const nearest = /nearest node (\d+)/.exec(message);
  if (nearest) return panel.querySelector<HTMLElement>(`[data-key="${pointKey(Number(nearest[1]))}"]`);
  return null;
}

function showError(message: string, near?: HTMLElement | null): void {
  const target = near ?? inputOf(message);
  if (!target) {
    const general = $('plan-error');
    general.textContent = message;
    general.hidden = false;
    return;
  }
  target.classList.add('has-error');
  const row = target.closest('tr');
  if (row) {
    row.classList.add('has-error');
    const cell = element('td', { colspan: String(row.children.length) }, [message]);
    row.after(element('tr', { class: 'field-error error', role: 'alert' }, [cell]));
  } else {
    (target.closest('label') ?? target).after(element('p', { class: 'field-error error', role: 'alert' }, [message]));
  }
  const index = /points\[(\d+)\]/.exec(target.closest('tr')?.dataset.key ?? target.dataset.key ?? '');
  if (index) redrawNodes(new Set([Number(index[1])]));
}

// ---- The nodal points on the picture ----

function nodePoints(): Point[] {
  if (state.method === 'ptp1') return state.ptp1.points.map((p) => [numeric(p.x), numeric(p.y)] as Point);
  if (state.method === 'cpc') return state.cpc.points;
  return [];
}

function redrawNodes(faulty: Set<number> = new Set()): void {
  view.setNodes(nodePoints().filter((p) => p.every(Number.isFinite)), state.selected, faulty);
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
    return round(best === wanted ? wanted : best + Math.sign(wanted - best) * -0.02, 3);
  } catch {
    return wanted;
  }
}

view.events = {
  async add(point) {
    const p: Point = [round(point[0], 3), round(point[1], 3)];
    if (state.method === 'ptp1') {
      const nodes = state.ptp1.points;
      const previous = nodes[nodes.length - 1];
      let heading = -Math.PI / 2, wanted = 0.4;
      if (previous) {
        heading = round(Math.atan2(p[1] - numeric(previous.y), p[0] - numeric(previous.x)), 3);
        // The previous node now leads here: it takes this heading at the same bucket angle
        // (f + g is the teeth direction), and slows where the path turns, as the paper's
        // Fig. 1 does, since the velocity's direction jumps there.
        const g = numeric(previous.heading), f = numeric(previous.cutting_angle);
        if (Number.isFinite(g) && Number.isFinite(f)) {
          const turn = Math.abs(Math.atan2(Math.sin(heading - g), Math.cos(heading - g)));
          previous.cutting_angle = round(f + g - heading, 3);
          if (nodes.length > 1 && turn > CORNER_TURN) previous.speed = CORNER_SPEED;
          previous.heading = heading;
          wanted = numeric(previous.cutting_angle);
        }
      }
      const cutting = await feasibleCuttingAngle(p, heading, Number.isFinite(wanted) ? wanted : 0.4);
      nodes.push({ x: p[0], y: p[1], speed: 0.2, heading, cutting_angle: cutting });
      state.selected = nodes.length - 1;
    } else if (state.method === 'cpc') {
      const needed = state.cpc.type === 'line' ? 2 : 3;
      if (state.cpc.points.length >= needed) return;
      state.cpc.points.push(p);
      state.selected = state.cpc.points.length - 1;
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
      if (column < 2) input.value = String(p[column]);
    });
    redrawNodes();
  },
  select(index) {
    state.selected = index;
    for (const row of panel.querySelectorAll('tr.selected')) row.classList.remove('selected');
    panel.querySelector(`[data-key="${pointKey(index)}"]`)?.classList.add('selected');
  },
};

// ---- The method panels ----

/** The program key of nodal point `index`, as the server names it in its errors. */
function pointKey(index: number): string {
  return (state.method === 'cpc' ? 'path.points' : 'points') + `[${index}]`;
}

function nodeTable(headers: string[], rows: HTMLElement[][], remove: (index: number) => void): HTMLTableElement {
  const table = element('table', { class: 'nodes', 'data-key': state.method === 'cpc' ? 'path' : 'points' });
  table.append(element('thead', {}, [element('tr', {}, ['#', ...headers, ''].map((h) => element('th', {}, [h])))]));
  const body = element('tbody');
  rows.forEach((cells, index) => {
    const button = element('button', { type: 'button', title: 'delete nodal point ' + index }, ['✕']);
    button.addEventListener('click', () => { remove(index); state.selected = null; renderPanel(); });
    const row = element('tr', { 'data-key': pointKey(index) },
      [element('td', {}, [String(index)]), ...cells.map((cell) => element('td', {}, [cell])), element('td', {}, [button])]);
    if (index === state.selected) row.classList.add('selected');
    body.append(row);
  });
  table.append(body);
  return table;
}

function ptp1Panel(): HTMLElement[] {
  const s = state.ptp1;
  const rows = s.points.map((node, k) => (['x', 'y', 'speed', 'heading', 'cutting_angle'] as const)
    .map((name) => field(`points[${k}].${name}`, node[name], (v) => { node[name] = v; })));
  return [
    element('p', { class: 'hint' }, ['Click the picture to place a nodal point, drag one to move it; edit them below. ' +
      'Heading g and cutting angle f in rad, speed r in m/s (units such as "30 deg" work too). ' +
      'On the picture, the arrow keys move the selected point (Shift: 10 cm), [ and ] select, Delete removes.']),
    field('total_time', s.total_time, (v) => { s.total_time = v; }, 'Total time [s]'),
    nodeTable(['x [m]', 'y [m]', 'speed [m/s]', 'heading [rad]', 'cutting angle [rad]'], rows,
      (k) => s.points.splice(k, 1)),
  ];
}

function cpcPanel(): HTMLElement[] {
  const s = state.cpc;
  const type = element('select', { 'data-key': 'path.type' }, [
    element('option', { value: 'line' }, ['line (2 points)']), element('option', { value: 'arc' }, ['arc (start, on, end)'])]);
  type.value = s.type;
  type.addEventListener('change', () => { s.type = type.value as 'line' | 'arc'; s.points = s.points.slice(0, s.type === 'line' ? 2 : 3); renderPanel(); });
  const close = element('input', { type: 'checkbox', 'data-key': 'close_cycle' });
  close.checked = s.close_cycle;
  close.addEventListener('change', () => { s.close_cycle = close.checked; });
  const rows = s.points.map((point, k) => [0, 1].map((c) =>
    field(`path.points[${k}][${c}]`, point[c], (v) => { point[c] = numeric(v); })));
  return [
    element('p', { class: 'hint' }, ['Click the picture to place the path\'s points, drag them to move them.']),
    element('label', {}, ['Path ', type]),
    field('speed', s.speed, (v) => { s.speed = v; }, 'Speed [m/s]'),
    field('cutting_angle', s.cutting_angle, (v) => { s.cutting_angle = v; }, 'Cutting angle δ₀ [rad]'),
    field('cutting_angle_step', s.cutting_angle_step, (v) => { s.cutting_angle_step = v; }, 'Step Δδ [rad]'),
    element('span', { 'data-key': 'cutting_angle_range' }, [
      field('cutting_angle_range[0]', s.range[0], (v) => { s.range[0] = v; }, 'Range [rad]'),
      field('cutting_angle_range[1]', s.range[1], (v) => { s.range[1] = v; }, '…')]),
    element('label', {}, [close, ' close the cycle']),
    nodeTable(['x [m]', 'y [m]'], rows, (k) => s.points.splice(k, 1)),
  ];
}

/** Sliders and number fields per cylinder, moving the fixture (PTP2 and teach-in). */
function cylinderControls(): HTMLElement {
  const box = element('div', { class: 'cylinders' });
  DRIVES.forEach((name, i) => {
    const [low, high] = drive!.range(i);
    const slider = element('input', { type: 'range', min: String(low), max: String(high), step: '0.001',
      value: String(drive!.position[i]), 'aria-label': name + ' cylinder', id: 'slider-' + name });
    const number = element('output', { id: 'length-' + name }, [drive!.position[i].toFixed(3)]);
    slider.addEventListener('input', () => drive!.set(i, Number(slider.value)));
    const keys = Object.entries(LEVER_KEYS).filter(([, [d]]) => d === i).map(([k]) => k.toUpperCase()).join('/');
    box.append(element('label', { class: 'cylinder' }, [`${name} [m] (${keys}) `, slider, ' ', number]));
  });
  return box;
}

function ptp2Panel(): HTMLElement[] {
  const s = state.ptp2;
  const store = element('button', { type: 'button', id: 'store' }, ['Store pose (Enter)']);
  store.addEventListener('click', storePose);
  const interpolation = element('select', { 'data-key': 'interpolation' },
    ['linear', 'blend', 'cubic'].map((name) => element('option', { value: name }, [name])));
  interpolation.value = s.interpolation;
  interpolation.addEventListener('change', () => { s.interpolation = interpolation.value; });
  const mode = element('select', { 'data-key': 'timing.mode' },
    TIMING_MODES.map((name) => element('option', { value: name }, [name])));
  mode.value = s.mode;
  mode.addEventListener('change', () => { s.mode = mode.value; renderPanel(); });
  const rows = s.points.map((point, k) => [0, 1, 2].map((c) =>
    field(`points[${k}][${c}]`, point[c], (v) => { point[c] = numeric(v); })));
  const parts: HTMLElement[] = [
    element('p', { class: 'hint' }, ['Move the fixture with the sliders or hold the keys, then store the pose as a nodal point ' +
      '(the paper\'s "tracing the fixture\'s current position").']),
    cylinderControls(), store,
    element('label', {}, ['Interpolation ', interpolation]),
    element('label', {}, ['Timing ', mode]),
  ];
  if (['proportional', 'trapezoid'].includes(s.mode)) {
    parts.push(field('timing.total_time', s.total_time, (v) => { s.total_time = v; }, 'Total time [s]'));
  }
  parts.push(nodeTable(['boom [m]', 'arm [m]', 'bucket [m]'], rows, (k) => s.points.splice(k, 1)));
  return parts;
}

function storePose(): void {
  if (state.method !== 'ptp2' || !drive) return;
  state.ptp2.points.push(drive.position.map((v) => round(v, 6)) as Triple);
  renderPanel();
}

function teachPanel(): HTMLElement[] {
  const s = state.teach;
  const record = element('button', { type: 'button', id: 'record' }, [drive?.recording ? 'Stop recording' : 'Record']);
  record.addEventListener('click', () => {
    if (drive!.recording) {
      void finishRecording(drive!.stopRecording()!);
    } else {
      trail = [];
      drive!.startRecording();
      renderPanel();
    }
  });
  const close = element('input', { type: 'checkbox', 'data-key': 'close_cycle' });
  close.checked = s.close_cycle;
  close.addEventListener('change', () => { s.close_cycle = close.checked; });
  // Replay: plan the recording (decimated, the cycle closed) and play it.
  const replay = element('button', { type: 'button', id: 'replay' }, ['Replay']);
  replay.addEventListener('click', async () => {
    await run(false);
    if (state.plan) play();
  });
  const samples = s.recording ? s.recording.t.length : 0;
  const source = s.source === 'plant' ? ' by the simulated drives' : s.source === 'screen' ? ' as moved on screen' : '';
  return [
    element('p', { class: 'hint' }, ['Record, then drive the fixture with the keys (Q/A boom, W/S arm, E/D bucket) or a ' +
      'gamepad (left stick: boom and bucket, right stick: arm). On stop, your levers drive the simulated valves and their ' +
      'sensors\' readings are the recording. Then plan to replay it decimated, the cycle closed.']),
    cylinderControls(), record,
    element('p', { id: 'recorded', 'data-key': 'recording' }, [`${samples} samples recorded${source} (${(samples * 0.01).toFixed(2)} s)`]),
    field('decimate', s.decimate, (v) => { s.decimate = numeric(v); }, 'Keep every N-th sample'),
    element('label', {}, [close, ' close the cycle']),
    replay,
  ];
}

/** After recording: the levers drive the simulated valves on the server, whose sensors' readings
 * become the recording (as `exmo teach` records); without a plant, the motion on screen is it. */
async function finishRecording(session: Session): Promise<void> {
  const s = state.teach;
  if (!state.machine?.plant) {
    s.recording = session.positions;
    s.source = 'screen';
    renderPanel();
    return;
  }
  try {
    const answer = await api.teach(state.machineName, session.start, session.levers);
    s.recording = answer.recording;
    s.source = 'plant';
    trail = zipPath(answer.tool_path);
    const r = answer.recording, last = r.t.length - 1;
    drive!.setMachine(state.machine, [r.boom[last], r.arm[last], r.bucket[last]]);
    drive!.onMove = showPose;
    showPose(drive!.position);
    renderPanel();
  } catch (error) {
    s.recording = null;
    renderPanel();
    showError(error instanceof Error ? error.message : String(error), $('record'));
  }
}

/** The faults a simulation injects, one row each (the program's `faults`). */
function faultsPanel(): HTMLElement {
  const box = element('fieldset', { class: 'faults', 'data-key': 'faults' }, [element('legend', {}, ['Faults to simulate'])]);
  state.faults.forEach((fault, k) => {
    const kind = element('select', { 'data-key': `faults[${k}].kind` }, FAULT_KINDS.map((name) => element('option', { value: name }, [name])));
    kind.value = fault.kind;
    kind.addEventListener('change', () => {
      state.faults[k] = { kind: kind.value, at: fault.at };
      if (kind.value === 'pump_drop') state.faults[k].fraction = 0.5;
      if (['sensor_freeze', 'sensor_jump', 'valve_stuck'].includes(kind.value)) state.faults[k].drive = 'bucket';
      if (kind.value === 'sensor_jump') state.faults[k].offset = '50 mm';
      renderPanel();
    });
    const row = element('div', { class: 'fault', 'data-key': `faults[${k}]` }, [kind]);
    if (fault.drive !== undefined) {
      const drive = element('select', { 'data-key': `faults[${k}].drive` }, DRIVES.map((name) => element('option', { value: name }, [name])));
      drive.value = fault.drive;
      drive.addEventListener('change', () => { fault.drive = drive.value; });
      row.append(drive);
    }
    row.append(field(`faults[${k}].at`, fault.at, (v) => { fault.at = v; }, 'at [s]'));
    if (fault.fraction !== undefined) {
      row.append(field(`faults[${k}].fraction`, fault.fraction, (v) => { fault.fraction = v; }, 'fraction'));
    }
    if (fault.offset !== undefined) {
      row.append(field(`faults[${k}].offset`, fault.offset, (v) => { fault.offset = v; }, 'offset'));
    }
    const remove = element('button', { type: 'button', title: 'remove fault ' + k }, ['✕']);
    remove.addEventListener('click', () => { state.faults.splice(k, 1); renderPanel(); });
    row.append(remove);
    box.append(row);
  });
  const add = element('button', { type: 'button', id: 'add-fault' }, ['Add a fault']);
  add.addEventListener('click', () => { state.faults.push({ kind: 'valve_stuck', drive: 'bucket', at: 3 }); renderPanel(); });
  box.append(add);
  return box;
}

function renderPanel(): void {
  clearErrors();
  const parts = { ptp1: ptp1Panel, ptp2: ptp2Panel, cpc: cpcPanel, teach_in: teachPanel }[state.method]();
  panel.replaceChildren(...parts, faultsPanel());
  redrawNodes();
  view.setTrail(state.method === 'teach_in' ? trail : []);
}

// ---- Drawing the fixture as it is moved ----

let poseRequest: Promise<void> | null = null;
/** The tip's positions drawn while recording. */
let trail: Point[] = [];
let poseWanted: Triple | null = null;

/** Solves and draws the fixture at `lengths`; one request at a time, the latest position wins. */
function showPose(lengths: Triple): void {
  poseWanted = [...lengths];
  DRIVES.forEach((name, i) => {
    const slider = document.getElementById('slider-' + name) as HTMLInputElement | null;
    if (slider && document.activeElement !== slider) slider.value = String(lengths[i]);
    const output = document.getElementById('length-' + name);
    if (output) output.textContent = lengths[i].toFixed(3);
  });
  if (poseRequest) return;
  poseRequest = (async () => {
    while (poseWanted) {
      const wanted = poseWanted;
      poseWanted = null;
      try {
        const pose = await api.fk(state.machineName, wanted);
        view.drawFixture(pose.fixture);
        if (drive?.recording) {
          trail.push(pose.tip);
          view.setTrail(trail);
        }
        $('hint').textContent = `tip x ${pose.tip[0].toFixed(3)} m, y ${pose.tip[1].toFixed(3)} m, ` +
          `bucket angle ${pose.bucket_angle.toFixed(3)} rad`;
      } catch (error) {
        $('hint').textContent = error instanceof Error ? error.message : String(error);
      }
    }
    poseRequest = null;
  })();
  if (drive?.recording) {
    const recorded = document.getElementById('recorded');
    if (recorded) recorded.textContent = `recording: ${drive.recording.t.length} samples`;
  }
}

// ---- Planning, and showing the plan ----

function zipPath([xs, ys]: [number[], number[]]): Point[] {
  return xs.map((x, k) => [x, ys[k]] as Point);
}

/** Plans (or plans and simulates) the program on the server and shows the answer or its error. */
async function run(simulate: boolean): Promise<void> {
  clearErrors();
  const buttons = [$<HTMLButtonElement>('plan'), $<HTMLButtonElement>('simulate')];
  for (const button of buttons) button.disabled = true;
  try {
    if (simulate) {
      const answer = await api.simulate(program());
      showPlan(answer);
      showSimulation(answer);
    } else {
      showPlan(await api.plan(program()));
    }
  } catch (error) {
    showPlan(null);
    showError(error instanceof Error ? error.message : String(error));
  } finally {
    for (const button of buttons) button.disabled = false;
  }
}

function showPlan(answer: PlanAnswer | null): void {
  stopPlayback();
  state.plan = answer;
  state.simulation = null;
  $<HTMLButtonElement>('download-tracking').disabled = true;
  view.setActualPath([]);
  const events = $<HTMLTableElement>('events');
  events.hidden = true;
  events.tBodies[0].replaceChildren();
  $<HTMLButtonElement>('download-csv').disabled = !answer;
  $<HTMLButtonElement>('play').disabled = !answer;
  $<HTMLInputElement>('scrub').disabled = !answer;
  charts.clear();
  const summary = $('summary');
  summary.replaceChildren();
  view.setToolPath(answer ? zipPath(answer.plot.tool_path) : []);
  if (!answer) return;
  const s = answer.summary;
  const entries: [string, string][] = [
    ['Plan', `${s.method} on ${s.machine}, timing ${s.timing}`],
    ['Path', s.path],
    ['Duration', `${s.duration.toFixed(3)} s, ${s.samples} set points every ${(s.sample_time * 1e3).toFixed(0)} ms`],
    ['Peak speeds', DRIVES.map((d) => `${d} ${s.peak_speeds[d].toFixed(3)}`).join(', ') + ' m/s'],
    ['Peak pump flow', `${s.peak_pump_flow_l_min.toFixed(1)} of ${(s.limits.pump_flow * 60e3).toFixed(1)} l/min`],
    ...s.warnings.map((w) => ['Warning', w] as [string, string]),
  ];
  for (const [term, value] of entries) summary.append(element('dt', {}, [term]), element('dd', {}, [value]));

  const series = answer.plot.series;
  charts.add('Cylinder set points', 'm', series.t,
    DRIVES.map((d) => ({ label: d, values: series.cylinders[d], color: DRIVE_COLORS[d] })), 'setpoints');
  charts.add('Cylinder velocities', 'm/s', series.t,
    DRIVES.map((d) => ({ label: d, values: series.cylinder_rates[d], color: DRIVE_COLORS[d] })), 'velocities');
  charts.add('Pump flow', 'l/min', series.t, [
    { label: 'pump flow', values: series.pump_flow_l_min, color: '#444' },
    { label: 'limit', values: series.t.map(() => answer.plot.limits.pump_flow_l_min), color: '#999', dash: [6, 4] }], 'pump');
  charts.add('Cutting angle', 'deg', series.t,
    [{ label: 'cutting angle', values: series.cutting_angle_deg, color: '#8c564b' }], 'cutting');
  const scrub = $<HTMLInputElement>('scrub');
  scrub.max = String(s.duration);
  scrub.step = String(s.sample_time);
  seek(0);
}

/** The closed loop over the plan: actual against set point, the valve commands, the metrics and
 * the events, and the actual tool path on the picture. */
function showSimulation(answer: SimulateAnswer): void {
  state.simulation = answer;
  $<HTMLButtonElement>('download-tracking').disabled = false;
  const run = answer.simulation;
  view.setActualPath(zipPath(run.tool_path));
  for (const d of DRIVES) {
    charts.add(`${d}: set point and actual`, 'm', run.t, [
      { label: 'set point', values: run.set_point[d], color: '#999', dash: [6, 4] },
      { label: 'actual', values: run.actual[d], color: DRIVE_COLORS[d] }], 'tracking-' + d);
  }
  charts.add('Controller outputs (valve commands)', '[−1, 1]', run.t,
    DRIVES.map((d) => ({ label: d, values: run.command[d], color: DRIVE_COLORS[d] })), 'commands');
  const m = answer.metrics;
  const mm = (v: { boom: number; arm: number; bucket: number }) =>
    DRIVES.map((d) => `${d} ${(v[d] * 1e3).toFixed(2)}`).join(', ') + ' mm';
  const summary = $('summary');
  for (const [term, value] of [
    ['Tracking error rms', mm(m.rms_error)],
    ['Tracking error max', mm(m.max_error)],
    ['Off the planned path', `${(m.path_deviation_max * 1e3).toFixed(2)} mm at most`],
    ['Pump (simulated)', `peak ${(m.peak_pump_flow * 60e3).toFixed(1)} l/min; flow shared in ${m.flow_sharing.periods} periods`],
    ['Settled', m.settling_time != null ? `${m.settling_time.toFixed(2)} s after the last set point` : 'no'],
  ]) summary.append(element('dt', {}, [term]), element('dd', {}, [value]));
  const events = $<HTMLTableElement>('events');
  events.tBodies[0].replaceChildren(...m.events.map((event) => element('tr', { class: 'event ' + event.kind }, [
    element('td', {}, [event.time.toFixed(3)]), element('td', {}, [event.kind]), element('td', {}, [event.detail])])));
  events.hidden = m.events.length === 0;
}

// ---- Animation: play, pause, scrub ----

let playing: number | null = null;

function frameAt(t: number): number {
  const times = state.plan!.animation.t;
  let low = 0, high = times.length - 1;
  while (low < high) {
    const middle = (low + high + 1) >> 1;
    if (times[middle] <= t) low = middle; else high = middle - 1;
  }
  return low;
}

function seek(t: number): void {
  if (!state.plan || state.plan.animation.t.length === 0) return;
  view.drawFixture(state.plan.animation.fixture[frameAt(t)]);
  $<HTMLInputElement>('scrub').value = String(t);
  $('time').textContent = t.toFixed(2) + ' s';
  charts.mark(t);
}

function stopPlayback(): void {
  if (playing !== null) cancelAnimationFrame(playing);
  playing = null;
  $('play').textContent = 'Play';
}

function play(): void {
  if (!state.plan) return;
  if (playing !== null) { stopPlayback(); return; }
  const duration = state.plan.summary.duration;
  let t = Number($<HTMLInputElement>('scrub').value);
  if (t >= duration) t = 0;
  let last = performance.now();
  $('play').textContent = 'Pause';
  const frame = (now: number) => {
    t = Math.min(duration, t + (now - last) / 1000);
    last = now;
    seek(t);
    if (t >= duration) { stopPlayback(); return; }
    playing = requestAnimationFrame(frame);
  };
  playing = requestAnimationFrame(frame);
}

// ---- Files: download and load ----

function download(name: string, text: string, type: string): void {
  const link = element('a', { href: URL.createObjectURL(new Blob([text], { type })), download: name });
  document.body.append(link);
  link.click();
  link.remove();
  setTimeout(() => URL.revokeObjectURL(link.href), 1000);
}

async function loadFile(file: File): Promise<void> {
  clearErrors();
  const text = await file.text();
  try {
    if (file.name.toLowerCase().endsWith('.csv')) {
      state.teach.recording = parseRecordingCsv(text);
      state.teach.source = 'file';
      state.method = 'teach_in';
      $<HTMLSelectElement>('method').value = 'teach_in';
    } else {
      const machine = applyProgram(YAML.parse(text));
      $<HTMLSelectElement>('method').value = state.method;
      if (machine !== null && machine !== state.machineName) await selectMachine(machine);
    }
    state.selected = null;
    showPlan(null);
    renderPanel();
  } catch (error) {
    showError(`${file.name}: ${error instanceof Error ? error.message : String(error)}`, $('load'));
  }
}

// ---- Machines ----

async function selectMachine(name: string): Promise<void> {
  const error = $('machine-error');
  error.hidden = true;
  try {
    const machine = await api.machine(name);
    state.machineName = name;
    state.machine = machine;
    $<HTMLSelectElement>('machine').value = name;
    view.setMachine(machine);
    const middle: Triple = [machine.cylinders.boom, machine.cylinders.arm, machine.cylinders.bucket]
      .map((c) => round((c.min_length + c.max_length) / 2, 6)) as Triple;
    if (drive) drive.setMachine(machine, middle); else drive = new HandDrive(machine, middle);
    drive.onMove = showPose;
    showPose(middle);
    showPlan(null);
    renderPanel();
  } catch (failure) {
    error.textContent = failure instanceof ApiError ? failure.message : String(failure);
    error.hidden = false;
  }
}

// ---- Keys ----

/** On the picture (focused), the arrow keys move the selected nodal point by 1 cm (10 cm with
 * Shift), Delete removes it, and Tab-free keys [ and ] select the previous or next one. */
function nodeKey(event: KeyboardEvent): boolean {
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

$('view').addEventListener('pointerdown', () => $('view').focus());
$('view').addEventListener('keydown', (event) => {
  if (nodeKey(event)) {
    event.preventDefault();
    event.stopPropagation();
  }
});

function typing(target: EventTarget | null): boolean {
  return target instanceof HTMLElement && (target.tagName === 'TEXTAREA' ||
    (target.tagName === 'INPUT' && (target as HTMLInputElement).type !== 'range') || target.tagName === 'SELECT');
}

document.addEventListener('keydown', (event) => {
  if (typing(event.target) || event.ctrlKey || event.metaKey || event.altKey) return;
  if (state.method !== 'ptp2' && state.method !== 'teach_in') return;
  if (event.key === 'Enter' && state.method === 'ptp2') { event.preventDefault(); storePose(); return; }
  if (drive?.press(event.key)) event.preventDefault();
});
document.addEventListener('keyup', (event) => { drive?.release(event.key); });
window.addEventListener('gamepadconnected', () => drive?.wake());
window.addEventListener('blur', () => { for (const key of Object.keys(LEVER_KEYS)) drive?.release(key); });

// ---- Wiring ----

$('method').addEventListener('change', (event) => {
  if (drive?.recording) drive.stopRecording();
  $('hint').textContent = '';
  state.method = (event.target as HTMLSelectElement).value as Method;
  state.selected = null;
  state.extra = {};
  showPlan(null);
  renderPanel();
});
$('machine').addEventListener('change', (event) => { void selectMachine((event.target as HTMLSelectElement).value); });
$('plan').addEventListener('click', () => { void run(false); });
$('simulate').addEventListener('click', () => { void run(true); });
$('download-tracking').addEventListener('click', () => {
  if (state.simulation) download('tracking.csv', state.simulation.tracking, 'text/csv');
});
$('play').addEventListener('click', play);
$('scrub').addEventListener('input', (event) => { stopPlayback(); seek(Number((event.target as HTMLInputElement).value)); });
$('download-csv').addEventListener('click', () => { if (state.plan) download('setpoints.csv', state.plan.table, 'text/csv'); });
$('download-yaml').addEventListener('click', () => download('program.yaml', YAML.stringify(program()), 'application/yaml'));
$('load').addEventListener('change', (event) => {
  const file = (event.target as HTMLInputElement).files?.[0];
  if (file) void loadFile(file);
});

async function start(): Promise<void> {
  const select = $<HTMLSelectElement>('machine');
  const names = await api.machines();
  select.replaceChildren(...names.map((name) => element('option', { value: name }, [name])));
  await selectMachine(names.includes('exact') ? 'exact' : names[0]);
  document.body.dataset.ready = 'true';
}

void start();
