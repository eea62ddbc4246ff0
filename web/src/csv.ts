// CSV as spreadsheets save it, read by the same rules as exmo's own reader (src/io/csv.cpp): a
// UTF-8 byte-order mark, CRLF line ends, blanks around fields and double-quoted fields
// ("t", "a ""b""") are read; blank lines are skipped.

/** The fields of one line, blanks trimmed and quotes removed. */
export function splitCsvLine(line: string): string[] {
  const fields: string[] = [];
  let k = 0;
  for (;;) {
    while (line[k] === ' ' || line[k] === '\t') k++;
    let field = '';
    if (line[k] === '"') {
      for (k++; k < line.length; k++) {
        if (line[k] !== '"') field += line[k];
        else if (line[k + 1] === '"') { field += '"'; k++; } else { k++; break; }
      }
    }
    const comma = line.indexOf(',', k);
    field += line.slice(k, comma < 0 ? undefined : comma).trim();
    fields.push(field);
    if (comma < 0) return fields;
    k = comma + 1;
  }
}

/** The table's columns by header name, each as numbers; an error names a missing column, or the
 * line and column of a field that is not a finite number. */
export function readCsvColumns(text: string, names: readonly string[], what: string): Record<string, number[]> {
  const lines = text.replace(/^\uFEFF/, '').split(/\r?\n/).map((line, k) => ({ line, number: k + 1 }))
    .filter(({ line }) => line.trim() !== '');
  if (lines.length === 0) throw new Error(`${what}: the file is empty (expected a header ${names.join(',')})`);
  const header = splitCsvLine(lines[0].line);
  const columns: Record<string, number[]> = {};
  for (const name of names) {
    const index = header.indexOf(name);
    if (index < 0) throw new Error(`${what}: missing column ${name} (the header must name ${names.join(', ')})`);
    columns[name] = lines.slice(1).map(({ line, number }) => {
      const field = splitCsvLine(line)[index] ?? '';
      const value = field === '' ? Number.NaN : Number(field);
      if (!Number.isFinite(value)) throw new Error(`${what}:${number}: ${name}: '${field}' is not a finite number`);
      return value;
    });
  }
  return columns;
}
