// Files: the set points, the tracking table and the program downloaded; a program (YAML or JSON)
// or a teach-in recording (CSV) loaded into the desk.
import YAML from 'yaml';
import { api } from './api';
import { $, element, state } from './desk';
import { clearErrors, showError } from './errors';
import { selectMachine } from './machine';
import { renderPanel } from './panels';
import { showPlan } from './plan';
import { applyProgram, parseRecordingCsv } from './program';
import { checkProgram } from './schema';

export function download(name: string, text: string, type: string): void {
  const link = element('a', { href: URL.createObjectURL(new Blob([text], { type })), download: name });
  document.body.append(link);
  link.click();
  link.remove();
  setTimeout(() => URL.revokeObjectURL(link.href), 1000);
}

/** setpoints.csv or tracking.csv of the plan shown, which the server streams from its program. */
export async function downloadTable(name: 'setpoints.csv' | 'tracking.csv'): Promise<void> {
  if (!state.planned) return;
  clearErrors();
  try {
    download(name, await api.table(name, state.planned), 'text/csv');
  } catch (error) {
    showError(error);
  }
}

export async function loadFile(file: File): Promise<void> {
  clearErrors();
  const text = await file.text();
  try {
    if (file.name.toLowerCase().endsWith('.csv')) {
      state.teach.recording = parseRecordingCsv(text);
      state.teach.source = 'file';
      state.method = 'teach_in';
      $<HTMLSelectElement>('method').value = 'teach_in';
    } else {
      const machine = applyProgram(checkProgram(YAML.parse(text)));
      $<HTMLSelectElement>('method').value = state.method;
      if (machine !== null && machine !== state.machineName) await selectMachine(machine, true);
    }
    state.selected = null;
    showPlan(null);
    renderPanel();
  } catch (error) {
    // The file input forgets the file, so that its name does not stay beside a program not loaded.
    $<HTMLInputElement>('load').value = '';
    showError(`${file.name}: ${error instanceof Error ? error.message : String(error)}`, $('load'));
  }
}
