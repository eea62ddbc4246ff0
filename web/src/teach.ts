// Teach-in's panel: record while driving the fixture by hand; on stop the levers drive the
// simulated valves on the server, whose sensors' readings are the recording; then replay it.
import { api } from './api';
import { $, angleOf, element, state } from './desk';
import type { Recording, Session } from './drive';
import { showError } from './errors';
import { cylinderControls, showPose } from './machine';
import { field } from './page';
import { renderPanel } from './panels';
import { run, zipPath } from './plan';
import { play } from './playback';
import { siValue } from './quantity';

export function teachPanel(): HTMLElement[] {
  const s = state.teach;
  const record = element('button', { type: 'button', id: 'record' }, [state.drive?.recording ? 'Stop recording' : 'Record']);
  record.addEventListener('click', () => {
    const drive = state.drive!;
    if (drive.recording) {
      void finishRecording(drive.stopRecording()!);
    } else {
      state.trail = [];
      drive.startRecording();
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
    field('decimate', s.decimate, (v) => { s.decimate = siValue(v, 'number'); }, 'Keep every N-th sample', 'number'),
    element('label', {}, [close, ' close the cycle']),
    replay,
  ];
}

/** A recording moved on screen as a program holds it: a teach-in recording in joints is in exmo's
 * angles θ, also on a machine imported from URDF, whose levers move its URDF positions q. */
function programRecording(positions: Recording): Recording {
  const angles = (drive: number, values: number[]) => values.map((v) => Number(angleOf(drive, v).toFixed(6)));
  return { t: positions.t, boom: angles(0, positions.boom), arm: angles(1, positions.arm), bucket: angles(2, positions.bucket) };
}

/** After recording: the levers drive the simulated valves on the server, whose sensors' readings
 * become the recording (as `exmo teach` records); without a plant, the motion on screen is it. */
async function finishRecording(session: Session): Promise<void> {
  const s = state.teach;
  if (!state.machine?.plant) {
    s.recording = programRecording(session.positions);
    s.source = 'screen';
    renderPanel();
    return;
  }
  try {
    const answer = await api.teach(state.machineName, session.start, session.levers);
    s.recording = answer.recording;
    s.source = 'plant';
    state.trail = zipPath(answer.tool_path);
    const r = answer.recording, last = r.t.length - 1;
    const drive = state.drive!;
    drive.setMachine(state.machine, [r.boom[last], r.arm[last], r.bucket[last]]);
    drive.onMove = showPose;
    showPose(drive.position);
    renderPanel();
  } catch (error) {
    s.recording = null;
    renderPanel();
    showError(error, $('record'));
  }
}
