// The method panel: the present method's panel (ptp1.ts, ptp2.ts, cpc.ts, teach.ts, cycle.ts) with the
// faults under it, drawn afresh from the state whenever it changes.
import { cpcPanel } from './cpc';
import { cyclePanel } from './cycle';
import { state } from './desk';
import { clearErrors } from './errors';
import { faultsPanel } from './faults';
import { panel, redrawNodes, view } from './page';
import { markStale } from './plan';
import { ptp1Panel } from './ptp1';
import { ptp2Panel } from './ptp2';
import { teachPanel } from './teach';

/** Draws the panel afresh after an edit, which makes the results on screen stale. */
export function renderPanel(): void {
  clearErrors();
  markStale();
  const parts = { ptp1: ptp1Panel, ptp2: ptp2Panel, cpc: cpcPanel, teach_in: teachPanel, cycle: cyclePanel }[state.method]();
  panel.replaceChildren(...parts, faultsPanel());
  redrawNodes();
  view.setTrail(state.method === 'teach_in' ? state.trail : []);
}
