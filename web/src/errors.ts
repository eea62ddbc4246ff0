// Errors next to the input that caused them: the server names the input by its key path
// (`program.points[1].x`, docs/web.md), and the error goes under the row or field whose program
// key is that key or holds it (`recording` holds `recording.bucket[12]`), its nodal point marked
// on the picture; an error naming no input the panel shows goes under the Plan button.
import { ApiError } from './api';
import { $, element, state } from './desk';
import { fenceBreak } from './fences';
import { firstUnreadable, panel, redrawNodes } from './page';

export function clearErrors(): void {
  if (state.fenceBreak) {
    state.fenceBreak = null;
    redrawNodes();
  }
  for (const node of document.querySelectorAll('.field-error')) node.remove();
  for (const node of document.querySelectorAll('.has-error')) node.classList.remove('has-error');
  const general = $('plan-error');
  general.hidden = true;
  general.textContent = '';
}

/** The prefix of the keys of the request's program; the panel's inputs carry the program's keys. */
const PROGRAM = 'program.';

/** The panel's input for a key path of the request: the one with the longest program key that is
 * the key or holds it; null for a key outside the program or one no input shows. */
export function inputAt(key: string | null): HTMLElement | null {
  if (!key?.startsWith(PROGRAM)) return null;
  const wanted = key.slice(PROGRAM.length);
  let best: HTMLElement | null = null;
  for (const node of panel.querySelectorAll<HTMLElement>('[data-key]')) {
    const candidate = node.dataset.key!;
    const holds = candidate !== '' && (wanted === candidate || wanted.startsWith(candidate + '.') ||
      wanted.startsWith(candidate + '['));
    if (holds && (!best || candidate.length > best.dataset.key!.length)) best = node;
  }
  return best;
}

/** A message as the desk shows it: without the file and line of the program (`program:1: `,
 * meaningless for the program the desk sent), and without the key when it stands beside that
 * key's input. */
export function deskMessage(message: string, shownAt: string | null): string {
  const text = message.replace(/^program:\d+: /, '');
  return shownAt && text.startsWith(shownAt + ': ') ? text.slice(shownAt.length + 2) : text;
}

/** Shows an error next to `near`, or next to the input its key names (an ApiError's), or under
 * the Plan button. */
export function showError(error: unknown, near?: HTMLElement | null): void {
  const target = near ?? (error instanceof ApiError ? inputAt(error.key) : null);
  // A plan refused for crossing a fence: the fence turns red on the picture, the message beside it.
  const broken = error instanceof ApiError ? fenceBreak(error.message) : null;
  if (broken) {
    state.fenceBreak = broken;
    redrawNodes();
  }
  const key = error instanceof ApiError && error.key?.startsWith(PROGRAM) ? error.key.slice(PROGRAM.length) : null;
  const message = deskMessage(error instanceof Error ? error.message : String(error), target && !near ? key : null);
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
  const node = target.closest<HTMLElement>('[data-node]')?.dataset.node;
  if (node !== undefined) redrawNodes(new Set([Number(node)]));
}

/** Shows, beside it, the first field whose text cannot be read, so that nothing is planned or
 * downloaded from a value the screen does not show; whether there was one. */
export function showUnreadable(): boolean {
  const first = firstUnreadable();
  if (!first) return false;
  clearErrors();
  showError(new Error(first.message), inputAt(PROGRAM + first.key));
  return true;
}
