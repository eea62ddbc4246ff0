// The plan's animation: play, pause and scrub move the fixture along the plan and the charts'
// cursors with it.
import { $, state } from './desk';
import { charts, view } from './page';

function frameAt(t: number): number {
  const times = state.plan!.animation.t;
  let low = 0, high = times.length - 1;
  while (low < high) {
    const middle = (low + high + 1) >> 1;
    if (times[middle] <= t) low = middle; else high = middle - 1;
  }
  return low;
}

export function seek(t: number): void {
  if (!state.plan || state.plan.animation.t.length === 0) return;
  view.drawFixture(state.plan.animation.fixture[frameAt(t)]);
  $<HTMLInputElement>('scrub').value = String(t);
  $('time').textContent = t.toFixed(2) + ' s';
  charts.mark(t);
}

export function stopPlayback(): void {
  if (state.playing !== null) cancelAnimationFrame(state.playing);
  state.playing = null;
  $('play').textContent = 'Play';
}

export function play(): void {
  if (!state.plan) return;
  if (state.playing !== null) { stopPlayback(); return; }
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
    state.playing = requestAnimationFrame(frame);
  };
  state.playing = requestAnimationFrame(frame);
}
