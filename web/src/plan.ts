// Planning (or simulating) on the server, and showing the answer: the summary, the tool path on
// the picture, the charts, and for a simulation the closed loop's runs, metrics and events.
import { api, type PlanAnswer, type Point, type SimulateAnswer } from './api';
import { $, coordinateNames, element, shownOf, state, wrapAngle } from './desk';
import { clearErrors, showError, showUnreadable } from './errors';
import { charts, view } from './page';
import { seek, stopPlayback } from './playback';
import { DRIVES, DRIVE_COLORS } from './plots';
import { program } from './program';
import { checkProgram } from './schema';

export function zipPath([xs, ys]: [number[], number[]]): Point[] {
  return xs.map((x, k) => [x, ys[k]] as Point);
}

/** Plans (or plans and simulates) the program on the server and shows the answer or its error.
 * While it works, the page says so and offers to cancel, and the results on screen, the old
 * ones, are dimmed. A cancelled request keeps them. */
export async function run(simulate: boolean): Promise<void> {
  clearErrors();
  if (showUnreadable()) return;
  state.running?.abort();
  const running = new AbortController();
  state.running = running;
  const buttons = [$<HTMLButtonElement>('plan'), $<HTMLButtonElement>('simulate')];
  for (const button of buttons) button.disabled = true;
  const busy = $('busy');
  const started = performance.now();
  const what = simulate ? 'Simulating' : 'Planning';
  const tick = () => { $('busy-text').textContent = `${what}… ${((performance.now() - started) / 1000).toFixed(1)} s`; };
  tick();
  const timer = window.setInterval(tick, 100);
  busy.hidden = false;
  document.body.dataset.busy = 'true';
  try {
    const sent = checkProgram(program());
    if (simulate) {
      const answer = await api.simulate(sent, running.signal);
      showPlan(answer);
      showSimulation(answer);
    } else {
      showPlan(await api.plan(sent, running.signal));
    }
    state.planned = sent;
  } catch (error) {
    if (running.signal.aborted) {
      showError(new Error(`${what.toLowerCase()} cancelled; the results shown are the last plan's`));
    } else {
      showPlan(null);
      showError(error);
    }
  } finally {
    window.clearInterval(timer);
    if (state.running === running) {
      state.running = null;
      busy.hidden = true;
      delete document.body.dataset.busy;
      for (const button of buttons) button.disabled = false;
      $<HTMLButtonElement>('simulate').disabled = !state.machine?.plant;
    }
  }
}

/** Cancels the plan or simulation under way: the desk stops waiting for it. (The server finishes
 * the call, which a library call cannot leave halfway, and its answer is dropped.) */
export function cancelRun(): void {
  state.running?.abort();
}

/** After an edit: the results on screen are no longer the program's, until it is planned again. */
export function markStale(): void {
  if (!state.plan || document.body.dataset.stale === 'true') return;
  document.body.dataset.stale = 'true';
  $('stale').hidden = false;
}

export function showPlan(answer: PlanAnswer | null): void {
  stopPlayback();
  state.plan = answer;
  delete document.body.dataset.stale;
  $('stale').hidden = true;
  state.simulation = null;
  document.getElementById('run-banner')?.remove();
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
  view.setApproaches(answer?.plot.fences?.map((fence) => fence.approach ?? null) ?? []);
  if (!answer) return;
  const s = answer.summary;
  // A joint machine (imported from URDF) is planned in joint angles, and has no pump.
  const joints = s.space === 'joints';
  // On a machine imported from URDF, its joints by their URDF names.
  const names = coordinateNames();
  const unit = joints ? 'rad' : 'm';
  const entries: [string, string][] = [
    ['Plan', `${s.method} on ${s.machine}, timing ${s.timing}`],
    ['Path', s.path],
    ['Duration', `${s.duration.toFixed(3)} s, ${s.samples} set points every ${(s.sample_time * 1e3).toFixed(0)} ms`],
    ['Peak speeds', DRIVES.map((d, i) => `${names[i]} ${s.peak_speeds[d].toFixed(3)}`).join(', ') + ` ${unit}/s`],
    ...(s.limits.pump_flow > 0 ? [['Peak pump flow',
      `${s.peak_pump_flow.toPrecision(3)} of ${s.limits.pump_flow.toPrecision(3)} m³/s`] as [string, string]] : []),
    ...s.warnings.map((w) => ['Warning', w] as [string, string]),
    ...s.notes.map((n) => ['Note', n] as [string, string]),
  ];
  for (const [term, value] of entries) summary.append(element('dt', {}, [term]), element('dd', {}, [value]));

  const series = answer.plot.series;
  // The plot's joint series are exmo's angles θ: shown as the desk shows joints (q there).
  const shown = (i: number, values: number[], rate: boolean) => joints ? values.map((v) => shownOf(i, v, rate)) : values;
  charts.add(joints ? 'Joint set points' : 'Cylinder set points', unit, series.t,
    DRIVES.map((d, i) => ({ label: names[i], values: shown(i, series.cylinders[d], false), color: DRIVE_COLORS[d] })), 'setpoints');
  charts.add(joints ? 'Joint velocities' : 'Cylinder velocities', unit + '/s', series.t,
    DRIVES.map((d, i) => ({ label: names[i], values: shown(i, series.cylinder_rates[d], true), color: DRIVE_COLORS[d] })),
    'velocities');
  if (s.limits.pump_flow > 0) {
    const toSi = (values: number[]) => values.map((v) => v / 60e3);
    charts.add('Pump flow', 'm³/s', series.t, [
      { label: 'pump flow', values: toSi(series.pump_flow_l_min), color: '#444' },
      { label: 'limit', values: series.t.map(() => s.limits.pump_flow), color: '#999', dash: [6, 4] }], 'pump');
  }
  // In rad, as every angle the desk takes and shows; the report's series is in degrees.
  charts.add('Cutting angle', 'rad', series.t,
    [{ label: 'cutting angle', values: series.cutting_angle_deg.map((v) => wrapAngle(v * Math.PI / 180)), color: '#8c564b' }],
    'cutting');
  const scrub = $<HTMLInputElement>('scrub');
  scrub.max = String(s.duration);
  scrub.step = String(s.sample_time);
  seek(0);
}

/** The closed loop over the plan: actual against set point, the valve commands, the metrics and
 * the events, and the actual tool path on the picture. */
/** What a run that did not complete says first: its stop with the time and cause, or the drive
 * that did not reach its end; null for a run that did. */
function runOutcome(m: SimulateAnswer['metrics']): string | null {
  if (m.stopped) {
    const stop = m.events.find((e) => e.kind === 'stop' || e.kind === 'estop');
    return `STOPPED at ${(m.stop_time ?? 0).toFixed(3)} s by ${stop ? stop.detail.split(':')[0] : 'a stop'}: ` +
      'the run did not complete (the events below say why)';
  }
  if (m.missed_end) {
    return `NOT REACHED: the ${m.missed_end.drive} cylinder ended ${(m.missed_end.distance * 1e3).toFixed(1)} mm ` +
      'from its last set point';
  }
  return null;
}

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
  charts.add('Controller outputs (valve commands)', '−1 … 1', run.t,
    DRIVES.map((d) => ({ label: d, values: run.command[d], color: DRIVE_COLORS[d] })), 'commands');
  const m = answer.metrics;
  const metres = (v: { boom: number; arm: number; bucket: number }) =>
    DRIVES.map((d) => `${d} ${v[d].toFixed(5)}`).join(', ') + ' m';
  const summary = $('summary');
  // A run that did not complete says so above everything else, so that it cannot be missed.
  const outcome = runOutcome(m);
  if (outcome) summary.before(element('p', { id: 'run-banner', class: 'run-banner', role: 'alert' }, [outcome]));
  for (const [term, value] of [
    ['Tracking error rms', metres(m.rms_error)],
    ['Tracking error max', metres(m.max_error)],
    ['Off the planned path', `${m.path_deviation_max.toFixed(5)} m at most`],
    ['Pump (simulated)', `peak ${m.peak_pump_flow.toPrecision(3)} m³/s; flow shared in ${m.flow_sharing.periods} periods`],
    ['Settled', m.settling_time != null ? `${m.settling_time.toFixed(2)} s after the last set point` : 'no'],
  ]) summary.append(element('dt', {}, [term]), element('dd', {}, [value]));
  const events = $<HTMLTableElement>('events');
  events.tBodies[0].replaceChildren(...m.events.map((event) => element('tr', { class: 'event ' + event.kind }, [
    element('td', {}, [event.time.toFixed(3)]), element('td', {}, [event.kind]), element('td', {}, [event.detail])])));
  events.hidden = m.events.length === 0;
}

