// Planning (or simulating) on the server, and showing the answer: the summary, the tool path on
// the picture, the charts, and for a simulation the closed loop's runs, metrics and events.
import { api, type PlanAnswer, type Point, type SimulateAnswer } from './api';
import { $, element, state } from './desk';
import { clearErrors, showError } from './errors';
import { charts, view } from './page';
import { seek, stopPlayback } from './playback';
import { DRIVES, DRIVE_COLORS } from './plots';
import { program } from './program';

export function zipPath([xs, ys]: [number[], number[]]): Point[] {
  return xs.map((x, k) => [x, ys[k]] as Point);
}

/** Plans (or plans and simulates) the program on the server and shows the answer or its error. */
export async function run(simulate: boolean): Promise<void> {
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
    showError(error);
  } finally {
    for (const button of buttons) button.disabled = false;
  }
}

export function showPlan(answer: PlanAnswer | null): void {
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

