// The faults a simulation injects (the program's `faults`), one row each, under every method's
// panel.
import { element, state } from './desk';
import { field } from './page';
import { renderPanel } from './panels';

/** The faults a simulation injects, one row each (the program's `faults`). */
export function faultsPanel(): HTMLElement {
  const box = element('fieldset', { class: 'faults', 'data-key': 'faults' }, [element('legend', {}, ['Faults to simulate'])]);
  state.faults.forEach((fault, k) => {
    const kind = element('select', { 'data-key': `faults[${k}].kind` }, state.schema!.fault_kinds.map((name) => element('option', { value: name }, [name])));
    kind.value = fault.kind;
    kind.addEventListener('change', () => {
      state.faults[k] = { kind: kind.value, at: fault.at };
      if (kind.value === 'pump_drop') state.faults[k].fraction = 0.5;
      if (['sensor_freeze', 'sensor_jump', 'valve_stuck'].includes(kind.value)) state.faults[k].drive = 'bucket';
      if (kind.value === 'sensor_jump') state.faults[k].offset = '50 mm';
      renderPanel();
    });
    const row = element('div', { class: 'fault', 'data-key': `faults[${k}]` }, [kind]);
    if (fault.drive !== undefined) {
      const drive = element('select', { 'data-key': `faults[${k}].drive` }, state.schema!.drives.map((name) => element('option', { value: name }, [name])));
      drive.value = fault.drive;
      drive.addEventListener('change', () => { fault.drive = drive.value; });
      row.append(drive);
    }
    row.append(field(`faults[${k}].at`, fault.at, (v) => { fault.at = v; }, 'at [s]', 'time'));
    if (fault.fraction !== undefined) {
      row.append(field(`faults[${k}].fraction`, fault.fraction, (v) => { fault.fraction = v; }, 'fraction', 'number'));
    }
    if (fault.offset !== undefined) {
      row.append(field(`faults[${k}].offset`, fault.offset, (v) => { fault.offset = v; }, 'offset', 'length'));
    }
    const remove = element('button', { type: 'button', title: 'remove fault ' + k }, ['✕']);
    remove.addEventListener('click', () => { state.faults.splice(k, 1); renderPanel(); });
    row.append(remove);
    box.append(row);
  });
  const add = element('button', { type: 'button', id: 'add-fault' }, ['Add a fault']);
  add.addEventListener('click', () => { state.faults.push({ kind: 'valve_stuck', drive: 'bucket', at: 3 }); renderPanel(); });
  box.append(add);
  return box;
}
