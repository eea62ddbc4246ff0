// Errors next to the input that caused them: under its row or field, the nodal point marked on
// the picture; an error naming no input the desk shows goes under the Plan button.
import { $, element } from './desk';
import { panel, pointKey, redrawNodes } from './page';

export function clearErrors(): void {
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

export function showError(message: string, near?: HTMLElement | null): void {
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
