// exmo's desk: choose a machine and a programming method, set the nodal points on the picture
// of the fixture, in a table or by moving the fixture, plan (or simulate) on the server, then
// watch the plan: the tool path, the fixture animated along it, and the runs plotted against time.
// The state is desk.ts's, the program it makes program.ts's; each method's panel is a module of
// its own (ptp1.ts, ptp2.ts, cpc.ts, teach.ts, cycle.ts, faults.ts under panels.ts), as are the
// errors (errors.ts), the plan's answer (plan.ts) and its animation (playback.ts). This file wires
// the page's controls to them and starts the desk.
import YAML from 'yaml';
import { api } from './api';
import { $, DESK_METHODS, element, METHOD_LABELS, state, type Method } from './desk';
import { LEVER_KEYS } from './drive';
import { showUnreadable } from './errors';
import { download, downloadTable, loadFile } from './files';
import { selectMachine } from './machine';
import { nodeEvents, nodeKey } from './nodes';
import { unreadable, view } from './page';
import { renderPanel } from './panels';
import { cancelRun, markStale, run, showPlan } from './plan';
import { play, seek, stopPlayback } from './playback';
import { program } from './program';
import { storePose } from './ptp2';
import { loadProgramSchema } from './schema';
import './style.css';

view.events = nodeEvents;

// ---- Keys ----

$('view').addEventListener('pointerdown', () => $('view').focus());
$('view').addEventListener('keydown', (event) => {
  if (viewKey(event) || nodeKey(event)) {
    event.preventDefault();
    event.stopPropagation();
  }
});

/** On the picture (focused), + and − zoom and 0 fits everything in. */
function viewKey(event: KeyboardEvent): boolean {
  const actions: Record<string, () => void> = { '+': () => view.zoom(0.8), '=': () => view.zoom(0.8), '-': () => view.zoom(1.25),
    '0': () => view.fit() };
  actions[event.key]?.();
  return event.key in actions;
}
$('zoom-in').addEventListener('click', () => view.zoom(0.8));
$('zoom-out').addEventListener('click', () => view.zoom(1.25));
$('zoom-fit').addEventListener('click', () => view.fit());

function typing(target: EventTarget | null): boolean {
  return target instanceof HTMLElement && (target.tagName === 'TEXTAREA' ||
    (target.tagName === 'INPUT' && (target as HTMLInputElement).type !== 'range') || target.tagName === 'SELECT');
}

document.addEventListener('keydown', (event) => {
  if (typing(event.target) || event.ctrlKey || event.metaKey || event.altKey) return;
  // Enter on a focused button presses that button, not the PTP2 store.
  if (event.target instanceof HTMLButtonElement && (event.key === 'Enter' || event.key === ' ')) return;
  if (state.method !== 'ptp2' && state.method !== 'teach_in') return;
  if (event.key === 'Enter' && state.method === 'ptp2') { event.preventDefault(); storePose(); return; }
  if (state.drive?.press(event.key)) event.preventDefault();
});
document.addEventListener('keyup', (event) => { state.drive?.release(event.key); });
window.addEventListener('gamepadconnected', () => state.drive?.wake());
window.addEventListener('blur', () => { for (const key of Object.keys(LEVER_KEYS)) state.drive?.release(key); });

// ---- Wiring ----

$('method').addEventListener('change', (event) => {
  if (state.drive?.recording) state.drive.stopRecording();
  $('hint').textContent = '';
  state.method = (event.target as HTMLSelectElement).value as Method;
  state.selected = null;
  state.extra = {};
  unreadable.clear();
  showPlan(null);
  renderPanel();
});
$('machine').addEventListener('change', (event) => { void selectMachine((event.target as HTMLSelectElement).value); });
$('plan').addEventListener('click', () => { void run(false); });
$('cancel').addEventListener('click', cancelRun);
// Any edit in the panel makes the results on screen stale (renderPanel and the picture's edits too).
$('method-panel').addEventListener('change', markStale);
$('simulate').addEventListener('click', () => { void run(true); });
$('download-tracking').addEventListener('click', () => { void downloadTable('tracking.csv'); });
$('play').addEventListener('click', play);
$('scrub').addEventListener('input', (event) => { stopPlayback(); seek(Number((event.target as HTMLInputElement).value)); });
$('download-csv').addEventListener('click', () => { void downloadTable('setpoints.csv'); });
$('download-yaml').addEventListener('click', () => {
  if (!showUnreadable()) download('program.yaml', YAML.stringify(program()), 'application/yaml');
});
$('load').addEventListener('change', (event) => {
  const file = (event.target as HTMLInputElement).files?.[0];
  if (file) void loadFile(file);
});

/** The library's methods, those the desk has a panel for offered, the others listed as not. */
function methodOptions(): HTMLOptionElement[] {
  return state.schema!.methods.map((name) => {
    const method = DESK_METHODS.find((known) => known === name);
    return method ? element('option', { value: method }, [METHOD_LABELS[method]])
      : element('option', { value: name, disabled: '' }, [`${name}: not edited on the desk (plan it with exmo plan)`]);
  });
}

async function start(): Promise<void> {
  state.schema = await api.schema();
  await loadProgramSchema();
  const methods = $<HTMLSelectElement>('method');
  methods.replaceChildren(...methodOptions());
  methods.value = state.method;
  const select = $<HTMLSelectElement>('machine');
  const names = await api.machines();
  select.replaceChildren(...names.map((name) => element('option', { value: name }, [name])));
  await selectMachine(names.includes('exact') ? 'exact' : names[0]);
  document.body.dataset.ready = 'true';
}

void start();
