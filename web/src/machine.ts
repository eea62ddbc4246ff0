// The machine, and its fixture moved by hand: choosing a preset draws it and its workspace; the
// sliders and the levers (drive.ts) move the fixture, which the server solves and the page draws.
import { api, ApiError, type Triple } from './api';
import { $, coordinateNames, coordinateRanges, element, jointMachine, round, state } from './desk';
import { HandDrive, LEVER_KEYS } from './drive';
import { view } from './page';
import { renderPanel } from './panels';
import { showPlan } from './plan';
import { DRIVES } from './plots';

/** Draws machine `name` and its workspace. Nodal points, poses and a recording made for
 * another machine no longer fit it, nor do the timing and limits chosen for it: they are reset,
 * and the hint says so; `keepProgram` keeps them (a loaded program that names this machine). */
export async function selectMachine(name: string, keepProgram = false): Promise<void> {
  const error = $('machine-error');
  error.hidden = true;
  try {
    const machine = await api.machine(name);
    const previous = state.machine?.name;
    state.machineName = name;
    state.machine = machine;
    $<HTMLSelectElement>('machine').value = name;
    view.setMachine(machine);
    // Only a machine with cylinders and valves can be simulated (not one imported from URDF).
    $<HTMLButtonElement>('simulate').disabled = !machine.plant;
    $('simulate').title = machine.plant ? '' : `${name} has no hydraulic plant to simulate (no cylinders)`;
    const middle = coordinateRanges(machine).map(([low, high]) => round((low + high) / 2, 6)) as Triple;
    if (state.drive) state.drive.setMachine(machine, middle); else state.drive = new HandDrive(machine, middle);
    state.drive.onMove = showPose;
    if (previous !== undefined && !keepProgram) resetProgram(previous);
    showPose(middle);
    showPlan(null);
    renderPanel();
  } catch (failure) {
    error.textContent = failure instanceof ApiError ? failure.message : String(failure);
    error.hidden = false;
  }
}

/** What was programmed for the machine before: cleared, with the defaults back. */
function resetProgram(previous: string): void {
  const cleared = state.ptp1.points.length + state.ptp2.points.length + state.cpc.points.length +
    (state.teach.recording ? 1 : 0) > 0;
  state.ptp1 = { total_time: 'min', points: [] };
  state.ptp2 = { ...state.ptp2, points: [], total_time: 10 };
  state.cpc = { ...state.cpc, points: [] };
  state.teach = { ...state.teach, recording: null, source: 'file' };
  state.trail = [];
  state.selected = null;
  state.extra = {};
  // A fault on a drive the machine has no valve for (a joint machine has none) cannot be simulated.
  if (jointMachine()) state.faults = [];
  $('machine-note').textContent = cleared ? `Machine changed from ${previous}: its nodal points, poses and recording were cleared, ` +
    'the total time set back to 10 s.' : '';
}

/** Sliders and number fields per cylinder, moving the fixture (PTP2 and teach-in); on a machine
 * imported from URDF per URDF joint, in its joint positions q. */
export function cylinderControls(): HTMLElement {
  const drive = state.drive!;
  const box = element('div', { class: 'cylinders' });
  const names = coordinateNames();
  DRIVES.forEach((name, i) => {
    const [low, high] = drive.range(i);
    const slider = element('input', { type: 'range', min: String(low), max: String(high), step: '0.001',
      value: String(drive.position[i]), 'aria-label': name + (jointMachine() ? ' joint' : ' cylinder'), id: 'slider-' + name });
    const number = element('output', { id: 'length-' + name }, [drive.position[i].toFixed(3)]);
    slider.addEventListener('input', () => state.drive!.set(i, Number(slider.value)));
    const keys = Object.entries(LEVER_KEYS).filter(([, [d]]) => d === i).map(([k]) => k.toUpperCase()).join('/');
    const what = jointMachine() ? `${names[i] === name ? name + ' joint' : names[i]} [rad]` : `${name} [m]`;
    box.append(element('label', { class: 'cylinder' }, [`${what} (${keys}) `, slider, ' ', number]));
  });
  return box;
}

/** Solves and draws the fixture at `lengths` (cylinder lengths, or a joint machine's joint
 * values: q on a machine imported from URDF); one request at a time, the latest position wins. */
export function showPose(lengths: Triple): void {
  const pose = state.pose;
  pose.wanted = [...lengths];
  DRIVES.forEach((name, i) => {
    const slider = document.getElementById('slider-' + name) as HTMLInputElement | null;
    if (slider && document.activeElement !== slider) slider.value = String(lengths[i]);
    const output = document.getElementById('length-' + name);
    if (output) output.textContent = lengths[i].toFixed(3);
  });
  if (pose.request) return;
  pose.request = (async () => {
    while (pose.wanted) {
      const wanted = pose.wanted;
      pose.wanted = null;
      try {
        const answer = await api.fk(state.machineName, jointMachine() ? 'joints' : 'cylinders', wanted);
        view.drawFixture(answer.fixture);
        if (state.drive?.recording) {
          state.trail.push(answer.tip);
          view.setTrail(state.trail);
        }
        $('hint').textContent = `tip x ${answer.tip[0].toFixed(3)} m, y ${answer.tip[1].toFixed(3)} m, ` +
          `bucket angle ${answer.bucket_angle.toFixed(3)} rad`;
      } catch (error) {
        $('hint').textContent = error instanceof Error ? error.message : String(error);
      }
    }
    pose.request = null;
  })();
  const drive = state.drive;
  if (drive?.recording) {
    const recorded = document.getElementById('recorded');
    if (recorded) recorded.textContent = `recording: ${drive.recording.t.length} samples`;
  }
}
